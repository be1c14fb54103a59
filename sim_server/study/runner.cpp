#include "sim_server/study/runner.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

#include "sim_server/core/det_math.hpp"
#include "sim_server/core/world_step.hpp"
#include "sim_server/driver/path_follower.hpp"
#include "sim_server/physics/car_physics.hpp"

namespace tunesim {

InputValues scheduled_inputs(const std::vector<InputKey>& keys, double t_s) {
  // The last key at or before t holds; a linear key ramps from the key before it.
  size_t next = 0;
  while (next < keys.size() && keys[next].at_s <= t_s) ++next;
  InputValues held = next > 0 ? keys[next - 1].values : InputValues{};
  if (next < keys.size() && keys[next].linear) {
    const double t0 = next > 0 ? keys[next - 1].at_s : 0.0;
    const double span = keys[next].at_s - t0;
    const double f = span > 0 ? std::clamp((t_s - t0) / span, 0.0, 1.0) : 1.0;
    const InputValues& to = keys[next].values;
    auto mix = [f](double a, double b) { return a + (b - a) * f; };
    held = {mix(held.throttle, to.throttle), mix(held.brake, to.brake), mix(held.steer, to.steer), mix(held.handbrake, to.handbrake)};
  }
  return held;
}

namespace {
std::string number_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}
}  // namespace

Result<double> place_car(const Manoeuvre& m, const Track& track, World& w) {
  const ManoeuvreStart& s = m.start;
  double heading = 0, curvature = 0;
  if (s.at == StartAt::Centreline) {
    const CentrelineSample c = track.centreline(s.u_m);
    heading = c.heading_rad;
    curvature = c.curvature_per_m;
    w.car = car_at_rest(w.params, track, track.surface(s.u_m, s.v_m).position_m, heading);
    if (s.design_speed_multiple > 0) {
      if (std::abs(c.curvature_per_m) < 1e-9 || std::abs(c.bank_rad) < 1e-6)
        return Error{"start.design_speed_multiple needs start.u_m on a banked arc (the design speed sqrt(g R tan(bank)) is "
                     "undefined where the curvature or the bank is 0)",
                     "start.design_speed_multiple", number_text(s.design_speed_multiple), "0 unless start.u_m is on a banked arc"};
    }
  } else {
    const Vec3 fwd = w.car.chassis.orientation * Vec3::UnitX();
    heading = det::atan2(fwd.y(), fwd.x());
    curvature = track.centreline(0).curvature_per_m;
    if (s.design_speed_multiple > 0)
      return Error{"start.design_speed_multiple needs start.at = \"centreline\" on a banked arc", "start.design_speed_multiple",
                   number_text(s.design_speed_multiple), "0 unless start.at = \"centreline\""};
  }
  double speed = s.speed_m_per_s;
  if (s.design_speed_multiple > 0) {
    const CentrelineSample c = track.centreline(s.u_m);
    speed = s.design_speed_multiple * std::sqrt(9.81 * det::tan(std::abs(c.bank_rad)) / std::abs(c.curvature_per_m));
  }
  w.car.chassis.position_m.z() += s.raise_m;
  // Along the strut axis (body -z), so each wheel centre stays where the rest pose put it.
  w.car.chassis.position_m += s.extend_m * (w.car.chassis.orientation * Vec3::UnitZ());
  for (auto& wheel : w.car.wheels) wheel.suspension_length_m += s.extend_m;
  const Vec3 fwd(det::cos(heading), det::sin(heading), 0);
  w.car.chassis.velocity_m_per_s = speed * fwd;
  if (s.match_curvature) w.car.chassis.angular_velocity_rad_per_s = Vec3(0, 0, speed * curvature);
  for (auto& wheel : w.car.wheels) wheel.spin_rad_per_s = speed / w.params.tyre.radius_m;
  return speed;
}

DriverSettings follower_settings(const Manoeuvre& m, const PhysicsParams& params, double start_speed_m_per_s) {
  DriverSettings settings;
  settings.max_steer_angle_rad = params.drivetrain.max_steer_angle_rad;
  settings.wheelbase_m = params.body.mount_m[0].x() - params.body.mount_m[2].x();
  if (m.driver.target_speed_m_per_s >= 0) settings.max_speed_m_per_s = m.driver.target_speed_m_per_s;
  else if (start_speed_m_per_s > 0) settings.max_speed_m_per_s = start_speed_m_per_s;
  settings.max_lateral_accel_m_per_s2 = m.driver.max_lateral_accel_m_per_s2;
  settings.speed_gain = m.driver.speed_gain;
  return settings;
}

Result<Trace> run_manoeuvre(const Manoeuvre& m, const Track& track, const PhysicsParams& params,
                            const std::atomic<bool>* cancel, std::vector<InputValues>* inputs) {
  World w = make_world(track, params);
  const Result<double> placed = place_car(m, track, w);
  if (auto* e = placed.if_error()) return *e;
  const double start_speed = *placed;

  std::optional<PathFollower> follower;
  if (m.driver.mode == DriverMode::PathFollower) follower.emplace(track, follower_settings(m, params, start_speed));
  const double hold_speed = m.driver.target_speed_m_per_s >= 0 ? m.driver.target_speed_m_per_s : start_speed;

  Trace tr;
  tr.tick_dt_s = params.tick_dt_s;
  tr.start_height_m = w.car.chassis.position_m.z();
  tr.start_speed_m_per_s = start_speed;
  const uint64_t max_ticks = static_cast<uint64_t>(std::ceil(m.stop.duration_s / params.tick_dt_s - 1e-9));
  // Up to 65 s at 1 kHz reserved (11 MB); longer runs grow. Reserving a 300 s limit in full
  // (53 MB) would take fresh pages from the kernel on every run instead of reusing the heap.
  tr.samples.reserve(std::min<uint64_t>(max_ticks, uint64_t{1} << 16));
  TickInputs in;
  TickReport report;
  double distance = 0;
  for (uint64_t tick = 0; tick < max_ticks; ++tick) {
    if (cancel && (tick & 1023) == 0 && cancel->load(std::memory_order_relaxed)) {
      return error("cancelled");
    }
    const double t_s = static_cast<double>(tick) * params.tick_dt_s;
    if (follower) {
      in.values = follower->drive(observe(w.car));
    } else {
      in.values = scheduled_inputs(m.inputs, t_s);
      if (m.driver.mode == DriverMode::HoldSpeed) {
        const double err = hold_speed - observe(w.car).speed_m_per_s;
        in.values.throttle = std::clamp(m.driver.speed_gain * err, 0.0, 1.0);
        in.values.brake = std::clamp(-m.driver.speed_gain * err, 0.0, 1.0);
      }
    }
    const Vec3 p0 = w.car.chassis.position_m;
    const double vz0 = w.car.chassis.velocity_m_per_s.z();
    if (inputs) inputs->push_back(in.values);
    step_world(w, track, in, report);

    TraceSample s;
    const ChassisState& c = w.car.chassis;
    s.t_s = static_cast<double>(tick + 1) * params.tick_dt_s;
    const Vec3 fwd = c.orientation * Vec3::UnitX();
    const Vec3 left = c.orientation * Vec3::UnitY();
    s.speed_m_per_s = c.velocity_m_per_s.dot(fwd);
    const double dx = c.position_m.x() - p0.x(), dy = c.position_m.y() - p0.y();
    distance += std::sqrt(dx * dx + dy * dy);  // hypot is not correctly rounded everywhere
    s.distance_m = distance;
    s.height_m = c.position_m.z();
    s.vertical_accel_m_per_s2 = (c.velocity_m_per_s.z() - vz0) / params.tick_dt_s;
    s.pitch_rad = det::asin(std::clamp(fwd.z(), -1.0, 1.0));
    s.roll_rad = det::asin(std::clamp(left.z(), -1.0, 1.0));
    s.yaw_rate_rad_per_s = c.angular_velocity_rad_per_s.z();
    for (int i = 0; i < kWheelCount; ++i) {
      const WheelState& wh = w.car.wheels[i];
      s.suspension_length_m[i] = wh.suspension_length_m;
      s.normal_force_n[i] = wh.normal_force_n;
      s.slip_ratio[i] = wh.slip_ratio;
      s.in_contact[i] = wh.in_contact;
      s.sliding[i] = wh.sliding;
      s.max_newton_iterations = std::max(s.max_newton_iterations, wh.newton_iterations);
    }
    for (const SimEvent& e : report.events) s.grip_losses += e.kind == SimEventKind::GripLost;
    tr.samples.push_back(s);

    if (follower && follower->lap_completed() && !tr.lap_completed) {
      tr.lap_completed = true;
      tr.lap_time_s = s.t_s;
    }
    if (m.stop.lap_completed && tr.lap_completed) break;
    if (m.stop.speed_above_m_per_s > 0 && s.speed_m_per_s >= m.stop.speed_above_m_per_s) break;
    if (m.stop.speed_below_m_per_s > 0 && s.speed_m_per_s <= m.stop.speed_below_m_per_s) break;
  }
  tr.damper_clamp_ticks = w.car.counters.damper_clamp_hits;
  tr.newton_failures = w.car.counters.newton_failures;
  return tr;
}

}  // namespace tunesim
