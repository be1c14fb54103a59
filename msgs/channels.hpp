#pragma once
// Channel names of one server instance: TUNESIM/<instance>/<NAME> (see msgs/README.md).
#include <string>
#include <string_view>

namespace tunesim::channels {

constexpr std::string_view kPrefix = "TUNESIM/";  // every channel of every instance
constexpr std::string_view kDefaultInstance = "sim";
constexpr std::string_view kState = "STATE";
constexpr std::string_view kStatus = "STATUS";
constexpr std::string_view kEvents = "EVENTS";
constexpr std::string_view kInput = "INPUT";
constexpr std::string_view kInputAck = "INPUT_ACK";
constexpr std::string_view kRequest = "REQUEST";
constexpr std::string_view kReply = "REPLY";
constexpr std::string_view kTuning = "TUNING";
constexpr std::string_view kFrameRequest = "FRAME_REQUEST";
constexpr std::string_view kFrame = "FRAME";

// "TUNESIM/<instance>/<name>"
inline std::string name(std::string_view instance, std::string_view channel) {
  std::string s(kPrefix);
  s.append(instance);
  s.push_back('/');
  s.append(channel);
  return s;
}
// Regex matching every channel of an instance (for Bus::subscribe_pattern / lcm-spy).
inline std::string all_pattern(std::string_view instance) {
  return std::string(kPrefix) + std::string(instance) + "/.*";
}

}  // namespace tunesim::channels
