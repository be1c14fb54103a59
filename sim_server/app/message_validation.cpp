#include "sim_server/app/message_validation.hpp"

#include <cmath>
#include <sstream>

#include "sim_server/transport/lcm_codec.hpp"
#include "sim_server/tuning/parameter_table.hpp"

namespace tunesim::app {

namespace {
std::string num(double v) { return format_number(v); }  // exact: an integer is never printed as 2.14748e+09
Error range_error(const std::string& field, double v, const std::string& range) {
  return Error{field + " = " + num(v) + " out of range " + range, field, num(v), range};
}
bool in_range(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }
}  // namespace

Result<void> decode_input(const uint8_t* data, size_t size, tunesim::input_t& out) {
  return transport::decode_message(data, size, out);
}

Result<void> decode_request(const uint8_t* data, size_t size, tunesim::request_t& out) {
  return transport::decode_message(data, size, out);
}

Result<void> decode_frame_request(const uint8_t* data, size_t size, tunesim::frame_request_t& out) {
  return transport::decode_message(data, size, out);
}

Result<void> validate_client_id(const std::string& message, const std::string& id) {
  if (id.empty() || id.size() > kMaxClientIdChars)
    return error(message + ".client_id = '" + id.substr(0, 80) + "' must be 1.." + std::to_string(kMaxClientIdChars) +
           " printable characters");
  for (char c : id)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f)
      return error(message + ".client_id contains a byte outside printable ASCII (allowed: 1.." +
           std::to_string(kMaxClientIdChars) + " printable ASCII characters)");
  return {};
}

Result<void> validate_input(const tunesim::input_t& in) {
  if (auto e = validate_client_id("input_t", in.client_id); !e) return e;
  if (in.seq < 0) return error("input_t.seq = " + std::to_string(in.seq) + " out of range [0, 2^63)");
  const int mask = static_cast<uint8_t>(in.value_mask);
  if (mask & ~0x0f)
    return error("input_t.value_mask = " + std::to_string(mask) +
           " has unknown bits (allowed: THROTTLE=1 | BRAKE=2 | STEER=4 | HANDBRAKE=8, 0..15)");
  if ((mask & tunesim::input_t::THROTTLE) && !in_range(in.throttle, 0, 1))
    return range_error("input_t.throttle", in.throttle, "[0, 1]");
  if ((mask & tunesim::input_t::BRAKE) && !in_range(in.brake, 0, 1))
    return range_error("input_t.brake", in.brake, "[0, 1]");
  if ((mask & tunesim::input_t::STEER) && !in_range(in.steer, -1, 1))
    return range_error("input_t.steer", in.steer, "[-1, 1]");
  if ((mask & tunesim::input_t::HANDBRAKE) && !in_range(in.handbrake, 0, 1))
    return range_error("input_t.handbrake", in.handbrake, "[0, 1]");
  if (in.event_count < 0 || in.event_count > tunesim::input_t::MAX_EVENTS)
    return error("input_t.event_count = " + std::to_string(in.event_count) + " out of range [0, " +
           std::to_string(tunesim::input_t::MAX_EVENTS) + "]");
  for (size_t i = 0; i < in.events.size(); ++i)
    if (in.events[i] < 1 || in.events[i] > 4)
      return error("input_t.events[" + std::to_string(i) + "] = " + std::to_string(in.events[i]) +
             " is not a known event (allowed 1 RESET_CAR, 2 SHIFT_UP, 3 SHIFT_DOWN, 4 TOGGLE_AUTO_GEARBOX)");
  return {};
}

const char* request_kind_name(int32_t kind) {
  static const char* names[] = {"UNKNOWN",  "PAUSE",    "PLAY",     "STEP",          "SET_RUN_MODE", "RESET_CAR",
                                "GET_TUNING", "SET_TUNING", "GET_STATUS", "HISTORY",  "SNAPSHOT",     "REVERT",
                                "REPLAY",   "TAKEOVER", "CLEAR_HISTORY", "SAVE",    "LOAD",         "SET_TUNING_VALUES",
                                "RUN_MANOEUVRE"};
  if (kind >= 1 && kind <= 18) return names[kind];
  return names[0];
}

Result<void> validate_request(const tunesim::request_t& r) {
  using R = tunesim::request_t;
  if (auto e = validate_client_id("request_t", r.client_id); !e) return e;
  if (r.request_id < 0) return error("request_t.request_id = " + std::to_string(r.request_id) + " out of range [0, 2^63)");
  if (r.kind < R::PAUSE || r.kind > R::RUN_MANOEUVRE)
    return error("request_t.kind = " + std::to_string(r.kind) +
           " is not a known request kind (allowed 1..18: PAUSE, PLAY, STEP, SET_RUN_MODE, RESET_CAR, GET_TUNING, "
           "SET_TUNING, GET_STATUS, HISTORY, SNAPSHOT, REVERT, REPLAY, TAKEOVER, CLEAR_HISTORY, SAVE, LOAD, "
           "SET_TUNING_VALUES, RUN_MANOEUVRE)");
  if (r.text.size() > static_cast<size_t>(R::MAX_TEXT_BYTES))
    return error("request_t.text is " + std::to_string(r.text.size()) + " bytes, more than the allowed " +
           std::to_string(R::MAX_TEXT_BYTES));
  switch (r.kind) {
    case R::STEP:
      if (r.count < 1 || r.count > R::MAX_STEP_COUNT)
        return error("request_t.count = " + std::to_string(r.count) + " out of range [1, " + std::to_string(R::MAX_STEP_COUNT) + "]");
      break;
    case R::SET_RUN_MODE:
      if (r.mode < R::MODE_REALTIME || r.mode > R::MODE_MAX)
        return error("request_t.mode = " + std::to_string(r.mode) + " is not a run mode (allowed 0 realtime, 1 factor, 2 max)");
      if (r.mode == R::MODE_FACTOR && !in_range(r.factor, R::MIN_SPEED_FACTOR, R::MAX_SPEED_FACTOR))
        return range_error("request_t.factor", r.factor, "[" + num(R::MIN_SPEED_FACTOR) + ", " + num(R::MAX_SPEED_FACTOR) + "]");
      break;
    case R::SET_TUNING:
    case R::SET_TUNING_VALUES:
      if (r.text.empty()) return error("request_t.text is empty (expected a tuning TOML document or key=value pairs)");
      break;
    case R::REVERT:
      if (r.tick < 0) return error("request_t.tick = " + std::to_string(r.tick) + " out of range [0, 2^63)");
      break;
    case R::REPLAY:
      if (r.from_tick < -1) return error("request_t.from_tick = " + std::to_string(r.from_tick) + " out of range [-1, 2^63)");
      if (r.to_tick < -1) return error("request_t.to_tick = " + std::to_string(r.to_tick) + " out of range [-1, 2^63)");
      if (r.from_tick >= 0 && r.to_tick >= 0 && r.to_tick <= r.from_tick)
        return error("request_t.to_tick = " + std::to_string(r.to_tick) + " must be greater than from_tick " +
               std::to_string(r.from_tick));
      break;
    case R::SAVE:
    case R::LOAD:
      if (r.text.empty()) return error("request_t.text is empty (expected a file path)");
      break;
    case R::RUN_MANOEUVRE:
      if (r.text.empty()) return error("request_t.text is empty (expected a manoeuvre name, e.g. settle)");
      break;
    default:
      break;
  }
  return {};
}

Result<void> validate_frame_request(const tunesim::frame_request_t& r) {
  if (auto e = validate_client_id("frame_request_t", r.client_id); !e) return e;
  if (r.request_id < 0) return error("frame_request_t.request_id = " + std::to_string(r.request_id) + " out of range [0, 2^63)");
  using F = tunesim::frame_request_t;
  if (r.width < F::MIN_WIDTH || r.width > F::MAX_WIDTH)
    return range_error("frame_request_t.width", r.width, "[" + num(F::MIN_WIDTH) + ", " + num(F::MAX_WIDTH) + "]");
  if (r.height < F::MIN_HEIGHT || r.height > F::MAX_HEIGHT)
    return range_error("frame_request_t.height", r.height, "[" + num(F::MIN_HEIGHT) + ", " + num(F::MAX_HEIGHT) + "]");
  if (r.camera < 0 || r.camera > 3)
    return error("frame_request_t.camera = " + std::to_string(r.camera) + " is not a camera (allowed 0 chase, 1 orbit, 2 top-down, 3 free)");
  if (r.format < 0 || r.format > 1)
    return error("frame_request_t.format = " + std::to_string(r.format) + " is not a format (allowed 0 PNG, 1 raw RGBA)");
  if (!std::isfinite(r.orbit_angle_rad)) return error("frame_request_t.orbit_angle_rad = " + num(r.orbit_angle_rad) + " must be finite");
  if (!std::isfinite(r.camera_distance_m) || (r.camera_distance_m != 0 && (r.camera_distance_m < 1 || r.camera_distance_m > 500)))
    return range_error("frame_request_t.camera_distance_m", r.camera_distance_m, "0 (default) or [1, 500] m");
  if (!std::isfinite(r.camera_height_m) || (r.camera_height_m != 0 && (r.camera_height_m < 0.1 || r.camera_height_m > 200)))
    return range_error("frame_request_t.camera_height_m", r.camera_height_m, "0 (default) or [0.1, 200] m");
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(r.eye_m[i]) || std::fabs(r.eye_m[i]) > 1e6)
      return range_error("frame_request_t.eye_m[" + std::to_string(i) + "]", r.eye_m[i], "[-1e6, 1e6] m");
    if (!std::isfinite(r.target_m[i]) || std::fabs(r.target_m[i]) > 1e6)
      return range_error("frame_request_t.target_m[" + std::to_string(i) + "]", r.target_m[i], "[-1e6, 1e6] m");
  }
  if (r.camera == tunesim::frame_request_t::CAMERA_FREE && r.eye_m[0] == r.target_m[0] && r.eye_m[1] == r.target_m[1] &&
      r.eye_m[2] == r.target_m[2])
    return error("frame_request_t.eye_m equals target_m (a free camera needs eye != target)");
  return {};
}

}  // namespace tunesim::app
