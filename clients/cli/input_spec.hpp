#pragma once
// A driver input as the user states it: any subset of the continuous values plus events by
// name, validated on the client (ranges as in msgs/input_t.lcm) before it is sent.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sim_server/util/result.hpp"

namespace tunesim::cli {

struct InputSpec {
  std::optional<double> throttle;   // [0, 1]
  std::optional<double> brake;      // [0, 1]
  std::optional<double> steer;      // [-1, 1], positive steers left
  std::optional<double> handbrake;  // [0, 1]
  std::vector<int8_t> events;       // input_t EVENT_* codes, each in [1, 4]
  int8_t mask() const;
  bool empty() const { return mask() == 0 && events.empty(); }
};

// Event code for a name: reset_car, shift_up, shift_down, toggle_auto_gearbox (case-insensitive,
// '-' or '_'); nullopt when unknown.
std::optional<int8_t> event_code(const std::string& name);
const char* event_name(int8_t code);
const char* event_names_help();  // "reset_car, shift_up, shift_down, toggle_auto_gearbox"

// Ok when every given value is finite and in range; the error names field, value and range.
Result<void> validate_input_spec(const InputSpec& in);
// Sets one field from key=value text (throttle, brake, steer, handbrake, event); the error names it.
Result<void> set_input_field(InputSpec& in, const std::string& key, const std::string& value);

}  // namespace tunesim::cli
