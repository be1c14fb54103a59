#include "sim_server/demo/lap_run.hpp"

#include <algorithm>

#include "sim_server/core/world_step.hpp"
#include "sim_server/driver/path_follower.hpp"

namespace tunesim {

LapSummary drive_lap(const Track& track, const PhysicsParams& params, double max_time_s) {
  LapSummary s;
  World w = make_world(track, params);
  DriverSettings settings;
  settings.max_steer_angle_rad = params.drivetrain.max_steer_angle_rad;
  settings.wheelbase_m = params.body.mount_m[0].x() - params.body.mount_m[2].x();
  PathFollower driver(track, settings);
  TickInputs in;
  TickReport report;
  s.min_suspension_length_m.fill(1e9);
  std::array<uint64_t, kWheelCount> airborne{};
  const uint64_t max_ticks = static_cast<uint64_t>(max_time_s / params.tick_dt_s);
  const SuspensionParams& sp = params.suspension;
  while (!driver.lap_completed() && w.tick < max_ticks) {
    in.values = driver.drive(observe(w.car));
    // The runtime damper clamp sees the lengths at the start of the tick: count the same.
    bool below = false, above = false;
    for (const WheelState& wheel : w.car.wheels) {
      below = below || wheel.suspension_length_m < sp.min_length_m;
      above = above || wheel.suspension_length_m > sp.max_length_m;
    }
    s.below_min_length_ticks += below;
    s.above_max_length_ticks += above;
    s.outside_travel_ticks += below || above;
    step_world(w, track, in, report);
    s.max_speed_m_per_s = std::max(s.max_speed_m_per_s, w.car.chassis.velocity_m_per_s.norm());
    for (int i = 0; i < kWheelCount; ++i) {
      const double L = w.car.wheels[i].suspension_length_m;
      s.min_suspension_length_m[i] = std::min(s.min_suspension_length_m[i], L);
      s.max_compression[i] = std::max(s.max_compression[i], (sp.max_length_m - L) / (sp.max_length_m - sp.min_length_m));
      airborne[i] += !w.car.wheels[i].in_contact;
    }
    for (const SimEvent& e : report.events) {
      if (e.kind == SimEventKind::GearShift) ++s.gear_shifts;
      if (e.kind == SimEventKind::GripLost) ++s.grip_losses;
    }
  }
  s.completed = driver.lap_completed();
  s.ticks = w.tick;
  s.lap_time_s = w.tick * params.tick_dt_s;
  for (int i = 0; i < kWheelCount; ++i) s.airborne_fraction[i] = w.tick ? double(airborne[i]) / w.tick : 0;
  s.max_newton_iterations = w.car.counters.max_newton_iterations;
  s.newton_failures = w.car.counters.newton_failures;
  s.damper_clamp_ticks = w.car.counters.damper_clamp_hits;
  s.blocker_hits = w.car.counters.blocker_hits;
  return s;
}

}  // namespace tunesim
