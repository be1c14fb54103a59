#pragma once
// Runtime state of the car: what the simulation evolves tick by tick. Plain data; every field
// that affects the future is listed in for_each_field so snapshots capture all of it.
#include <array>
#include <cstdint>

#include "sim_server/physics/car_params.hpp"
#include "sim_server/physics/clamp_limits.hpp"

namespace tunesim {

// Chassis rigid body; world frame z up. angular velocity is in the world frame.
struct ChassisState {
  Vec3 position_m{0, 0, 0};          // centre of mass
  Quat orientation{1, 0, 0, 0};      // body -> world
  Vec3 velocity_m_per_s{0, 0, 0};
  Vec3 angular_velocity_rad_per_s{0, 0, 0};
};

struct WheelState {
  double suspension_length_m = 0;        // mount -> wheel centre along the body -z axis
  double suspension_velocity_m_per_s = 0;  // d/dt of the length (positive = extending)
  double spin_rad_per_s = 0;             // positive rolls the car forward
  double spin_angle_rad = 0;             // wrapped to [0, 2 pi), for rendering
  double steer_angle_rad = 0;            // positive = left
  // Tread deflection at the contact patch (tyre.hpp), along the wheel's forward and left ground
  // directions: the static-friction anchor. Released to the friction circle after each tick.
  double tread_deflection_x_m = 0;
  double tread_deflection_y_m = 0;
  double brake_wind_up_rad = 0;          // brake pad wind-up angle while the brake holds (drivetrain.hpp)
  // Contact found at the start of the last tick (also the Newton warm start).
  double contact_u_m = 0;                // track surface parameters of the closest point
  double contact_v_m = 0;
  Vec3 contact_point_m{0, 0, 0};
  Vec3 contact_normal{0, 0, 1};
  double penetration_m = 0;              // > 0 when the tyre touches the surface
  double normal_force_n = 0;
  double slip_ratio = 0;
  double slip_angle_rad = 0;
  uint32_t newton_iterations = 0;
  bool in_contact = false;
  bool sliding = false;                  // the friction circle limited the tyre force
};

struct DrivetrainState {
  int32_t gear = 1;                 // -1 reverse, 0 neutral, 1..gear_count
  int32_t target_gear = 1;          // gear being engaged while shift_timer_s > 0
  double shift_timer_s = 0;         // remaining shift time; drive torque is cut while > 0
  double engine_rpm = 900;
  bool auto_gearbox = true;
};

// One named run-time clamp (clamp_limits.hpp): ticks it bound, and its last requested / allowed value.
struct ClampCounter {
  uint64_t ticks = 0;
  double requested = 0;  // N s/m
  double allowed = 0;    // N s/m
};

// Counters since the last reset; they feed STATUS / EVENTS and the demo's report.
struct CarCounters {
  uint64_t damper_clamp_hits = 0;   // ticks where a suspension, compressed or contact damper clamp bound
  std::array<ClampCounter, kClampCount> clamps{};  // indexed by ClampName
  uint64_t blocker_hits = 0;        // contacts with blockers that began
  uint32_t max_newton_iterations = 0;
  uint32_t newton_failures = 0;     // solves that did not converge in the iteration limit
  bool blocker_contact = false;     // touching a blocker at the end of the last tick
};

struct CarState {
  ChassisState chassis;
  std::array<WheelState, kWheelCount> wheels{};
  DrivetrainState drivetrain;
  CarCounters counters;
};

template <class V>
void for_each_field(ChassisState& c, V&& visit) {
  visit_vec3("position_m", c.position_m, visit);
  visit_quat("orientation", c.orientation, visit);
  visit_vec3("velocity_m_per_s", c.velocity_m_per_s, visit);
  visit_vec3("angular_velocity_rad_per_s", c.angular_velocity_rad_per_s, visit);
}

template <class V>
void for_each_field(WheelState& w, V&& visit) {
  visit("suspension_length_m", w.suspension_length_m);
  visit("suspension_velocity_m_per_s", w.suspension_velocity_m_per_s);
  visit("spin_rad_per_s", w.spin_rad_per_s);
  visit("spin_angle_rad", w.spin_angle_rad);
  visit("steer_angle_rad", w.steer_angle_rad);
  visit("tread_deflection_x_m", w.tread_deflection_x_m);
  visit("tread_deflection_y_m", w.tread_deflection_y_m);
  visit("brake_wind_up_rad", w.brake_wind_up_rad);
  visit("contact_u_m", w.contact_u_m);
  visit("contact_v_m", w.contact_v_m);
  visit_vec3("contact_point_m", w.contact_point_m, visit);
  visit_vec3("contact_normal", w.contact_normal, visit);
  visit("penetration_m", w.penetration_m);
  visit("normal_force_n", w.normal_force_n);
  visit("slip_ratio", w.slip_ratio);
  visit("slip_angle_rad", w.slip_angle_rad);
  visit("newton_iterations", w.newton_iterations);
  visit("in_contact", w.in_contact);
  visit("sliding", w.sliding);
}

template <class V>
void for_each_field(DrivetrainState& d, V&& visit) {
  visit("gear", d.gear);
  visit("target_gear", d.target_gear);
  visit("shift_timer_s", d.shift_timer_s);
  visit("engine_rpm", d.engine_rpm);
  visit("auto_gearbox", d.auto_gearbox);
}

template <class V>
void for_each_field(CarCounters& c, V&& visit) {
  visit("damper_clamp_hits", c.damper_clamp_hits);
  for (int i = 0; i < kClampCount; ++i) {
    const std::string name = std::string("clamp.") + clamp_name(static_cast<ClampName>(i));
    visit(name + ".ticks", c.clamps[i].ticks);
    visit(name + ".requested", c.clamps[i].requested);
    visit(name + ".allowed", c.clamps[i].allowed);
  }
  visit("blocker_hits", c.blocker_hits);
  visit("max_newton_iterations", c.max_newton_iterations);
  visit("newton_failures", c.newton_failures);
  visit("blocker_contact", c.blocker_contact);
}

}  // namespace tunesim
