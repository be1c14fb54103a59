#include "sim_server/app/state_message.hpp"

#include <cmath>
#include <string>

#include "sim_server/core/det_math.hpp"

namespace tunesim::app {

namespace {
void put3(double (&dst)[3], const Vec3& v) {
  dst[0] = v.x();
  dst[1] = v.y();
  dst[2] = v.z();
}
}  // namespace

void fill_state(const SimLoop& loop, const StateExtras& extras, tunesim::state_t& s) {
  const World& w = loop.world();
  const PhysicsParams& p = w.params;
  s.tick = static_cast<int64_t>(w.tick);
  s.tick_dt_s = p.tick_dt_s;
  s.sim_time_s = static_cast<double>(w.tick) * p.tick_dt_s;
  s.paused = loop.paused();
  s.run_mode = static_cast<int8_t>(loop.run_mode());
  s.speed_factor = loop.speed_factor();
  s.replay_mode = extras.replay_mode;
  s.tuning_revision = extras.tuning_revision;

  const ChassisState& c = w.car.chassis;
  put3(s.position_m, c.position_m);
  s.orientation_wxyz[0] = c.orientation.w();
  s.orientation_wxyz[1] = c.orientation.x();
  s.orientation_wxyz[2] = c.orientation.y();
  s.orientation_wxyz[3] = c.orientation.z();
  put3(s.velocity_m_per_s, c.velocity_m_per_s);
  put3(s.angular_velocity_rad_per_s, c.angular_velocity_rad_per_s);
  const Vec3 forward = c.orientation * Vec3(1, 0, 0);
  s.yaw_rad = det::atan2(forward.y(), forward.x());
  s.forward_speed_m_per_s = c.velocity_m_per_s.dot(forward);
  s.speed_m_per_s = c.velocity_m_per_s.norm();

  const double travel = p.suspension.max_length_m - p.suspension.min_length_m;
  for (int i = 0; i < kWheelCount; ++i) {
    const WheelState& ws = w.car.wheels[i];
    tunesim::wheel_t& o = s.wheels[i];
    o.suspension_length_m = ws.suspension_length_m;
    o.suspension_compression =
        travel > 0 ? 1.0 - (ws.suspension_length_m - p.suspension.min_length_m) / travel : 0.0;
    o.suspension_velocity_m_per_s = ws.suspension_velocity_m_per_s;
    o.in_contact = ws.in_contact;
    o.airborne = !ws.in_contact;
    o.sliding = ws.sliding;
    put3(o.contact_point_m, ws.contact_point_m);
    put3(o.contact_normal, ws.contact_normal);
    o.penetration_m = ws.penetration_m;
    o.normal_force_n = ws.normal_force_n;
    o.slip_ratio = ws.slip_ratio;
    o.slip_angle_rad = ws.slip_angle_rad;
    o.spin_rad_per_s = ws.spin_rad_per_s;
    o.steer_angle_rad = ws.steer_angle_rad;
  }
  const DrivetrainState& d = w.car.drivetrain;
  s.gear = d.gear;
  s.target_gear = d.target_gear;
  s.engine_rpm = d.engine_rpm;
  s.auto_gearbox = d.auto_gearbox;
  s.throttle = w.input.throttle;
  s.brake = w.input.brake;
  s.steer = w.input.steer;
  s.handbrake = w.input.handbrake;
  s.damper_clamp_hits = static_cast<int64_t>(w.car.counters.damper_clamp_hits);
  s.blocker_hits = static_cast<int64_t>(w.car.counters.blocker_hits);
  s.blocker_contact = w.car.counters.blocker_contact;
  s.newton_failure_ticks = static_cast<int64_t>(w.events.newton_failure_ticks);
  s.grip_loss_ticks = static_cast<int64_t>(w.events.grip_loss_ticks);
  s.damper_clamp_ticks = static_cast<int64_t>(w.events.damper_clamp_ticks);
  s.blocker_contact_ticks = static_cast<int64_t>(w.events.blocker_contact_ticks);
  s.events_folded = static_cast<int64_t>(w.events.events_folded);
  s.clamp_count = kClampCount;
  for (int i = 0; i < kClampCount; ++i) {
    const ClampCounter& c = w.car.counters.clamps[i];
    s.clamp_names.push_back(clamp_name(static_cast<ClampName>(i)));
    s.clamp_ticks.push_back(static_cast<int64_t>(c.ticks));
    s.clamp_requested_n_s_per_m.push_back(c.requested);
    s.clamp_allowed_n_s_per_m.push_back(c.allowed);
  }
}

const char* event_name(SimEventKind kind) {
  switch (kind) {
    case SimEventKind::GearShift: return "GEAR_SHIFT";
    case SimEventKind::BlockerHit: return "BLOCKER_HIT";
    case SimEventKind::GripLost: return "GRIP_LOST";
    case SimEventKind::GripRegained: return "GRIP_REGAINED";
    case SimEventKind::DamperClamp: return "DAMPER_CLAMP";
    case SimEventKind::NewtonNotConverged: return "NEWTON_NOT_CONVERGED";
    case SimEventKind::CarReset: return "CAR_RESET";
    case SimEventKind::TuningApplied: return "TUNING_APPLIED";
    case SimEventKind::StateNotFinite: return "STATE_NOT_FINITE";
    case SimEventKind::NewtonConverged: return "NEWTON_CONVERGED";
    case SimEventKind::DamperClampEnded: return "DAMPER_CLAMP_ENDED";
    case SimEventKind::BlockerContactEnded: return "BLOCKER_CONTACT_ENDED";
  }
  return "UNKNOWN";
}

void fill_events(const World& world, const TickReport& report, tunesim::events_t& out) {
  out.tick = static_cast<int64_t>(world.tick);
  out.sim_time_s = static_cast<double>(world.tick) * world.params.tick_dt_s;
  out.events.clear();
  constexpr size_t kMaxEvents = 1024;
  for (const SimEvent& e : report.events) {
    if (out.events.size() >= kMaxEvents) break;
    tunesim::event_t m;
    m.kind = static_cast<int16_t>(e.kind);
    m.name = event_name(e.kind);
    m.wheel = e.wheel;
    m.value = e.value;
    if (e.kind == SimEventKind::NewtonConverged || e.kind == SimEventKind::GripRegained ||
        e.kind == SimEventKind::DamperClampEnded || e.kind == SimEventKind::BlockerContactEnded)
      m.text = "{\"ticks\":" + std::to_string(static_cast<int64_t>(e.value)) + "}";  // how long it lasted
    out.events.push_back(std::move(m));
  }
  out.count = static_cast<int32_t>(out.events.size());
}

}  // namespace tunesim::app
