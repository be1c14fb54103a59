#include "sim_server/transport/dds_qos.hpp"

#include "msgs/channels.hpp"

namespace tunesim::transport {

DdsQosClass dds_qos_class_for_channel(std::string_view channel) {
  const size_t slash = channel.rfind('/');
  const std::string_view last = slash == std::string_view::npos ? channel : channel.substr(slash + 1);
  if (last == channels::kState) return DdsQosClass::BestEffort;
  if (last == channels::kStatus || last == channels::kTuning) return DdsQosClass::Latched;
  return DdsQosClass::Reliable;
}

int64_t dds_writer_max_blocking_ns(std::string_view channel) {
  const size_t slash = channel.rfind('/');
  const std::string_view last = slash == std::string_view::npos ? channel : channel.substr(slash + 1);
  if (last == "INPUT_ACK" || last == "REPLY" || last == "EVENTS" || last == "STATUS" || last == "TUNING") return 0;
  return 50'000'000;
}

const char* dds_topic_name(DdsQosClass c) {
  switch (c) {
    case DdsQosClass::Reliable: return "tunesim_raw_reliable";
    case DdsQosClass::BestEffort: return "tunesim_raw_best_effort";
    case DdsQosClass::Latched: return "tunesim_raw_latched";
  }
  return "tunesim_raw_reliable";
}

}  // namespace tunesim::transport
