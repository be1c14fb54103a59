#include "sim_server/physics/input.hpp"

#include <cmath>
#include <sstream>

namespace tunesim {

const char* to_string(InputEvent e) {
  switch (e) {
    case InputEvent::ResetCar: return "reset_car";
    case InputEvent::ShiftUp: return "shift_up";
    case InputEvent::ShiftDown: return "shift_down";
    case InputEvent::ToggleAutoGearbox: return "toggle_auto_gearbox";
  }
  return "unknown";
}

std::optional<InputEvent> input_event_from_string(std::string_view name) {
  for (uint8_t v = kInputEventMin; v <= kInputEventMax; ++v)
    if (name == to_string(static_cast<InputEvent>(v))) return static_cast<InputEvent>(v);
  return std::nullopt;
}

namespace {
Result<void> check(const char* field, double value, double lo, double hi) {
  if (std::isfinite(value) && value >= lo && value <= hi) return {};
  std::ostringstream v, range;
  v << value;
  range << "[" << lo << ", " << hi << "]";
  return Error{std::string(field) + " = " + v.str() + " is outside the allowed range " + range.str(), field, v.str(),
               range.str()};
}
}  // namespace

Result<void> validate_input_values(const InputValues& v) {
  for (auto checked : {check("throttle", v.throttle, 0, 1), check("brake", v.brake, 0, 1),
                       check("steer", v.steer, -1, 1), check("handbrake", v.handbrake, 0, 1)})
    if (!checked) return checked;
  return {};
}

Result<void> validate_input_event(int value) {
  if (value >= kInputEventMin && value <= kInputEventMax) return {};
  std::ostringstream range;
  range << int(kInputEventMin) << ".." << int(kInputEventMax) << ": reset_car, shift_up, shift_down, toggle_auto_gearbox";
  return Error{"event = " + std::to_string(value) + " is not a known event (allowed " + range.str() + ")", "event",
               std::to_string(value), range.str()};
}

}  // namespace tunesim
