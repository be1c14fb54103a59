#pragma once
// Which DDS topic (and so which QoS) carries a channel, chosen by the last name component:
// STATE -> best effort, keep last; STATUS and TUNING -> reliable, transient-local, keep last 1
// per channel (late joiners get them); everything else (inputs, requests, replies, events,
// frames) -> reliable, keep all.
#include <string_view>

namespace tunesim::transport {

enum class DdsQosClass : int { Reliable = 0, BestEffort = 1, Latched = 2 };
constexpr int kDdsQosClassCount = 3;

DdsQosClass dds_qos_class_for_channel(std::string_view channel);
const char* dds_topic_name(DdsQosClass c);  // "tunesim_reliable", "tunesim_best_effort", "tunesim_latched"

}  // namespace tunesim::transport
