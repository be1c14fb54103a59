#include "sim_core.hpp"

#include <stdexcept>
#include <variant>

#include <tunesim/state_t.hpp>

#include "sim_server/app/state_message.hpp"
#include "sim_server/config/track_file.hpp"
#include "sim_server/core/clock.hpp"
#include "sim_server/core/det_math.hpp"
#include "sim_server/core/sim_loop.hpp"
#include "sim_server/core/world_step.hpp"
#include "sim_server/replay/world_processors.hpp"

namespace tunesim::py {

namespace {

// One pass over the state that either records names and shapes or writes values, so the layout
// and the filling cannot drift apart.
struct StateWriter {
  std::vector<std::pair<std::string, std::vector<size_t>>>* layout = nullptr;
  double* out = nullptr;
  void put(const char* name, double v) {
    if (layout) layout->push_back({name, {}});
    else *out++ = v;
  }
  void put3(const char* name, const Vec3& v) {
    if (layout) layout->push_back({name, {3}});
    else for (int i = 0; i < 3; ++i) *out++ = v[i];
  }
  template <class F>
  void wheels(const char* name, size_t inner, const World& w, F&& f) {
    if (layout) {
      layout->push_back({name, inner ? std::vector<size_t>{kWheelCount, inner} : std::vector<size_t>{kWheelCount}});
      return;
    }
    for (int i = 0; i < kWheelCount; ++i) f(w.car.wheels[i], out);
  }
};

void write_world(const World& w, StateWriter& s) {
  const ChassisState& c = w.car.chassis;
  const Vec3 forward = c.orientation * Vec3(1, 0, 0);
  s.put("tick", static_cast<double>(w.tick));
  s.put("sim_time_s", static_cast<double>(w.tick) * w.params.tick_dt_s);
  s.put3("position_m", c.position_m);
  if (s.layout) s.layout->push_back({"orientation_wxyz", {4}});
  else for (double q : {c.orientation.w(), c.orientation.x(), c.orientation.y(), c.orientation.z()}) *s.out++ = q;
  s.put3("velocity_m_per_s", c.velocity_m_per_s);
  s.put3("angular_velocity_rad_per_s", c.angular_velocity_rad_per_s);
  // As STATE computes them (sim_server/app/state_message.cpp).
  s.put("yaw_rad", s.layout ? 0.0 : det::atan2(forward.y(), forward.x()));
  s.put("forward_speed_m_per_s", c.velocity_m_per_s.dot(forward));
  s.put("speed_m_per_s", c.velocity_m_per_s.norm());
  const double travel = w.params.suspension.max_length_m - w.params.suspension.min_length_m;
  const double min_length = w.params.suspension.min_length_m;
  s.wheels("suspension_length_m", 0, w, [](const WheelState& x, double*& o) { *o++ = x.suspension_length_m; });
  s.wheels("suspension_compression", 0, w, [&](const WheelState& x, double*& o) {
    *o++ = travel > 0 ? 1.0 - (x.suspension_length_m - min_length) / travel : 0.0;
  });
  s.wheels("suspension_velocity_m_per_s", 0, w, [](const WheelState& x, double*& o) { *o++ = x.suspension_velocity_m_per_s; });
  s.wheels("spin_rad_per_s", 0, w, [](const WheelState& x, double*& o) { *o++ = x.spin_rad_per_s; });
  s.wheels("spin_angle_rad", 0, w, [](const WheelState& x, double*& o) { *o++ = x.spin_angle_rad; });
  s.wheels("steer_angle_rad", 0, w, [](const WheelState& x, double*& o) { *o++ = x.steer_angle_rad; });
  s.wheels("in_contact", 0, w, [](const WheelState& x, double*& o) { *o++ = x.in_contact; });
  s.wheels("sliding", 0, w, [](const WheelState& x, double*& o) { *o++ = x.sliding; });
  s.wheels("contact_point_m", 3, w, [](const WheelState& x, double*& o) { for (int i = 0; i < 3; ++i) *o++ = x.contact_point_m[i]; });
  s.wheels("contact_normal", 3, w, [](const WheelState& x, double*& o) { for (int i = 0; i < 3; ++i) *o++ = x.contact_normal[i]; });
  s.wheels("penetration_m", 0, w, [](const WheelState& x, double*& o) { *o++ = x.penetration_m; });
  s.wheels("normal_force_n", 0, w, [](const WheelState& x, double*& o) { *o++ = x.normal_force_n; });
  s.wheels("slip_ratio", 0, w, [](const WheelState& x, double*& o) { *o++ = x.slip_ratio; });
  s.wheels("slip_angle_rad", 0, w, [](const WheelState& x, double*& o) { *o++ = x.slip_angle_rad; });
  s.wheels("newton_iterations", 0, w, [](const WheelState& x, double*& o) { *o++ = x.newton_iterations; });
  const DrivetrainState& d = w.car.drivetrain;
  s.put("gear", d.gear);
  s.put("target_gear", d.target_gear);
  s.put("engine_rpm", d.engine_rpm);
  s.put("auto_gearbox", d.auto_gearbox);
  s.put("throttle", w.input.throttle);
  s.put("brake", w.input.brake);
  s.put("steer", w.input.steer);
  s.put("handbrake", w.input.handbrake);
  s.put("damper_clamp_hits", static_cast<double>(w.car.counters.damper_clamp_hits));
  s.put("blocker_hits", static_cast<double>(w.car.counters.blocker_hits));
  s.put("blocker_contact", w.car.counters.blocker_contact);
}

Track load_track(const std::string& path) {
  auto t = load_track_file(path);
  if (auto* e = t.if_error()) throw std::invalid_argument(e->message);
  return std::move(*t);
}

ResolvedTuning resolved_or_throw(Result<ResolvedTuning> t) {
  if (auto* e = t.if_error()) throw std::invalid_argument(e->message);
  return std::move(*t);
}

}  // namespace

SimCore::SimCore(const std::string& track_path, const TuningSpec& tuning)
    : track_(load_track(track_path)), tuning_(resolved_or_throw(resolve_tuning(tuning))) {
  world_ = make_world(track_, tuning_.solved.physics);
  pending_.values = world_.input;
  register_world_processors(registry_);
}

void SimCore::step(uint64_t ticks) {
  for (uint64_t i = 0; i < ticks; ++i) {
    step_world(world_, track_, pending_, report_);
    if (!pending_.events.empty()) pending_.events.clear();
    if (pending_.tuning) pending_.tuning.reset();
  }
}

void SimCore::set_input(const InputValues& values) {
  if (auto v = validate_input_values(values); !v) throw std::invalid_argument(v.error().message);
  pending_.values = values;
}

void SimCore::queue_event(InputEvent event) {
  pending_.events.push_back(event);
  if (event == InputEvent::ResetCar) pending_.values = InputValues{};  // as SimLoop does after a reset
}

void SimCore::retune(const TuningSpec& spec) {
  ResolvedTuning next = resolved_or_throw(resolve_tuning(spec));
  pending_.tuning = next.solved.physics;
  tuning_ = std::move(next);
}

const std::vector<std::pair<std::string, std::vector<size_t>>>& SimCore::state_layout() {
  static const auto layout = [] {
    std::vector<std::pair<std::string, std::vector<size_t>>> l;
    StateWriter w{&l, nullptr};
    write_world(World{}, w);
    return l;
  }();
  return layout;
}

size_t SimCore::state_size() {
  static const size_t n = [] {
    size_t total = 0;
    for (const auto& [name, shape] : state_layout()) {
      size_t k = 1;
      for (size_t d : shape) k *= d;
      total += k;
    }
    return total;
  }();
  return n;
}

void SimCore::write_state(std::span<double> out) const {
  if (out.size() != state_size()) throw std::invalid_argument("state buffer has " + std::to_string(out.size()) +
                                                              " doubles: must have " + std::to_string(state_size()));
  StateWriter w{nullptr, out.data()};
  write_world(world_, w);
}

Snapshot SimCore::snapshot() const {
  Snapshot s;
  take_snapshot(registry_, world_, s);
  return s;
}

void SimCore::restore(const Snapshot& snap) {
  World scratch = world_;  // restore_snapshot may leave a partly loaded world on error
  if (auto e = restore_snapshot(registry_, snap, scratch); !e) throw std::invalid_argument(e.error().message);
  world_ = scratch;
  pending_ = TickInputs{};
  pending_.values = world_.input;
}

InputValues SimCore::path_follower_inputs() {
  if (!follower_) follower_ = std::make_unique<PathFollower>(track_);
  return follower_->drive(observe(world_.car));
}

std::vector<uint8_t> SimCore::state_message(const StateMessageOptions& o) const {
  ManualClock clock;
  SimLoop loop(world_, track_, clock);
  loop.set_run_mode(static_cast<RunMode>(o.run_mode), o.speed_factor);
  if (o.paused) loop.pause();
  tunesim::state_t msg{};  // value-initialised: the auth fields stay zero (untagged)
  app::fill_state(loop, {static_cast<int8_t>(o.replay_mode), o.tuning_revision}, msg);
  std::vector<uint8_t> bytes(msg.getEncodedSize());
  msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

}  // namespace tunesim::py
