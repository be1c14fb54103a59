#pragma once
// Driver inputs: continuous values (held until changed) and discrete events (applied once, on
// the next tick). Ranges are validated at the boundary with validate_input_values().
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "sim_server/physics/fields.hpp"
#include "sim_server/util/result.hpp"

namespace tunesim {

struct InputValues {
  double throttle = 0;   // [0, 1]
  double brake = 0;      // [0, 1]
  double steer = 0;      // [-1, 1], positive steers left
  double handbrake = 0;  // [0, 1]
  bool operator==(const InputValues&) const = default;
};

enum class InputEvent : uint8_t {
  ResetCar = 1,           // car back to the start pose, at rest
  ShiftUp = 2,
  ShiftDown = 3,
  ToggleAutoGearbox = 4,
};
constexpr uint8_t kInputEventMin = 1;
constexpr uint8_t kInputEventMax = 4;

const char* to_string(InputEvent e);
std::optional<InputEvent> input_event_from_string(std::string_view name);
// The error names the field, the value and the allowed range.
Result<void> validate_input_values(const InputValues& v);
Result<void> validate_input_event(int value);

template <class V>
void for_each_field(InputValues& in, V&& visit) {
  visit("throttle", in.throttle);
  visit("brake", in.brake);
  visit("steer", in.steer);
  visit("handbrake", in.handbrake);
}

}  // namespace tunesim
