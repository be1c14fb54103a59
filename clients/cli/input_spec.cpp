#include "clients/cli/input_spec.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

#include "clients/cli/request_spec.hpp"
#include "tunesim/input_t.hpp"

namespace tunesim::cli {

using I = tunesim::input_t;
namespace {

struct EventName {
  const char* name;
  int8_t code;
};
constexpr EventName kEvents[] = {
    {"reset_car", I::EVENT_RESET_CAR},
    {"shift_up", I::EVENT_SHIFT_UP},
    {"shift_down", I::EVENT_SHIFT_DOWN},
    {"toggle_auto_gearbox", I::EVENT_TOGGLE_AUTO_GEARBOX}};

Error range_error(const char* field, double v, double lo, double hi) {
  std::ostringstream value, range;
  value << v;
  range << "[" << lo << ", " << hi << "]";
  return Error{std::string(field) + " = " + value.str() + " out of range " + range.str(), field, value.str(), range.str()};
}

}  // namespace

int8_t InputSpec::mask() const {
  int8_t m = 0;
  if (throttle) m |= I::THROTTLE;
  if (brake) m |= I::BRAKE;
  if (steer) m |= I::STEER;
  if (handbrake) m |= I::HANDBRAKE;
  return m;
}

std::optional<int8_t> event_code(const std::string& name) {
  std::string n = name;
  std::transform(n.begin(), n.end(), n.begin(), [](unsigned char c) { return c == '-' ? '_' : std::tolower(c); });
  for (const EventName& e : kEvents)
    if (n == e.name) return e.code;
  return std::nullopt;
}

const char* event_name(int8_t code) {
  for (const EventName& e : kEvents)
    if (code == e.code) return e.name;
  return "unknown";
}

const char* event_names_help() { return "reset_car, shift_up, shift_down, toggle_auto_gearbox"; }

Result<void> validate_input_spec(const InputSpec& in) {
  auto check = [](const char* field, const std::optional<double>& v, double lo, double hi) -> Result<void> {
    if (!v) return {};
    if (!std::isfinite(*v)) {
      const std::string range =
          "[" + std::to_string(static_cast<int>(lo)) + ", " + std::to_string(static_cast<int>(hi)) + "]";
      return Error{std::string(field) + " = " + std::to_string(*v) + " is not finite (allowed range " + range + ")",
                   field, std::to_string(*v), range};
    }
    if (*v < lo || *v > hi) return range_error(field, *v, lo, hi);
    return {};
  };
  for (auto checked : {check("throttle", in.throttle, 0, 1), check("brake", in.brake, 0, 1),
                       check("steer", in.steer, -1, 1), check("handbrake", in.handbrake, 0, 1)})
    if (!checked) return checked;
  if (in.events.size() > static_cast<size_t>(I::MAX_EVENTS)) {
    const std::string range = "[0, " + std::to_string(I::MAX_EVENTS) + "]";
    return Error{"event_count = " + std::to_string(in.events.size()) + " out of range " + range, "event_count",
                 std::to_string(in.events.size()), range};
  }
  for (int8_t e : in.events)
    if (e < I::EVENT_RESET_CAR || e > I::EVENT_TOGGLE_AUTO_GEARBOX)
      return Error{"event = " + std::to_string(e) + " out of range [1, 4]", "event", std::to_string(e), "[1, 4]"};
  return {};
}

Result<void> set_input_field(InputSpec& in, const std::string& key, const std::string& value) {
  if (key == "event" || key == "events") {
    std::stringstream ss(value);
    std::string one;
    while (std::getline(ss, one, ',')) {
      auto code = event_code(one);
      if (!code)
        return Error{"event = '" + one + "' is not one of " + event_names_help(), "event", one, event_names_help()};
      in.events.push_back(*code);
    }
    return {};
  }
  std::optional<double>* slot = key == "throttle"    ? &in.throttle
                                : key == "brake"     ? &in.brake
                                : key == "steer"     ? &in.steer
                                : key == "handbrake" ? &in.handbrake
                                                     : nullptr;
  if (!slot)
    return Error{"input field '" + key + "' is not one of throttle, brake, steer, handbrake, event", "input field", key,
                 "throttle, brake, steer, handbrake, event"};
  // NaN / Inf are parsed (not rejected here) so that validate_input_spec names the range.
  char* end = nullptr;
  double v = std::strtod(value.c_str(), &end);
  if (value.empty() || *end != '\0') return Error{key + " = '" + value + "' is not a number", key, value, "a number"};
  *slot = v;
  return {};
}

}  // namespace tunesim::cli
