#pragma once
// Which QoS a channel's DDS topic has, chosen by the last name component:
// STATE -> best effort, keep last; STATUS and TUNING -> reliable, transient-local, keep last 1
// per channel (late joiners get them); everything else (inputs, requests, replies, events,
// frames) -> reliable, keep all.
#include <cstdint>
#include <string_view>

namespace tunesim::transport {

enum class DdsQosClass : int { Reliable = 0, BestEffort = 1, Latched = 2 };
constexpr int kDdsQosClassCount = 3;

DdsQosClass dds_qos_class_for_channel(std::string_view channel);
// How long a reliable writer of the channel waits when its history is full (a reliable reader
// stopped acknowledging), in ns. 0 for what the daemon's sim and status threads publish
// (INPUT_ACK, REPLY, EVENTS, STATUS, TUNING): a stopped reader must not stall a tick, so the
// write fails at once and the sample is dropped (the daemon counts it). 50 ms for the rest:
// what clients send (INPUT, REQUEST, FRAME_REQUEST), FRAME (render thread, hundreds of kB per
// sample) and the envelope topics, so that a burst is flow-controlled instead of lost.
int64_t dds_writer_max_blocking_ns(std::string_view channel);
// The envelope topic of a QoS class, for bytes that are not a message of the channel's type:
// "tunesim_raw_reliable", "tunesim_raw_best_effort", "tunesim_raw_latched".
const char* dds_topic_name(DdsQosClass c);

}  // namespace tunesim::transport
