#pragma once
// Physics parameters: what the simulation integrates with (SI units). They are derived from
// designer parameters by sim_server/tuning; nothing here is meant to be typed by a designer.
// Plain data, trivially copyable, fixed size: a tuning is part of every snapshot.
#include <array>
#include <cstdint>

#include "sim_server/core/math.hpp"
#include "sim_server/physics/fields.hpp"

namespace tunesim {

constexpr int kWheelCount = 4;  // order: 0 front-left, 1 front-right, 2 rear-left, 3 rear-right
constexpr int kMaxTorquePoints = 12;
constexpr int kMaxGears = 8;

// Chassis as a rigid box; body frame x forward, y left, z up, origin at the centre of mass.
struct BodyParams {
  double car_mass_kg = 1200.0;          // sprung mass carried by the four springs
  double wheel_mass_kg = 10.0;          // each wheel, moving along its suspension axis
  Vec3 half_extents_m{2.1, 0.9, 0.35};  // box half sizes (x, y, z), also the inertia box
  Vec3 inertia_kg_m2{0, 0, 0};          // principal inertia, box formula m/3 (b^2+c^2) ...
  std::array<Vec3, kWheelCount> mount_m{};  // suspension top mounts in the body frame
  double drag_coefficient_n_s2_per_m2 = 0.4;  // aerodynamic drag F = -k |v| v
};

// Suspension: spring + damper inside [min_length_m, max_length_m]; beyond either end the stiff
// "compressed" spring and damper act on the excess (bump stop / droop stop).
struct SuspensionParams {
  double rest_length_m = 0.6;
  double min_length_m = 0.1;
  double max_length_m = 0.45;
  double grounded_length_m = 0.3;
  double elasticity_n_per_m = 0;
  double damper_n_s_per_m = 0;             // effective, after the damper clamp
  double compressed_elasticity_n_per_m = 0;
  double compressed_damper_n_s_per_m = 0;  // effective, after the damper clamp
};

// Tyre: penalty contact along the surface normal plus slip forces limited by a friction circle.
struct TyreParams {
  double radius_m = 0.35;
  double contact_stiffness_n_per_m = 200000.0;
  double contact_damper_n_s_per_m = 2000.0;  // effective, after the damper clamp
  double friction_coefficient = 1.1;
  double longitudinal_stiffness_n = 60000.0;   // dFx / d(slip ratio) at zero slip
  double cornering_stiffness_n_per_rad = 50000.0;  // dFy / d(slip angle) at zero slip
  double low_speed_m_per_s = 2.0;   // slip denominators never go below this speed
  double spin_inertia_kg_m2 = 0.0;  // 0.5 m r^2 when solved
};

// Engine, gearbox, brakes, steering. Rear-wheel drive through an open differential.
struct DrivetrainParams {
  std::array<double, kMaxTorquePoints> torque_curve_rpm{};
  std::array<double, kMaxTorquePoints> torque_curve_nm{};
  int32_t torque_point_count = 0;
  std::array<double, kMaxGears> gear_ratios{};  // forward gears 1..gear_count
  int32_t gear_count = 0;
  double reverse_ratio = 3.2;
  double final_drive_ratio = 3.7;
  double idle_rpm = 900.0;
  double redline_rpm = 6800.0;
  double shift_up_rpm = 6200.0;
  double shift_down_rpm = 2500.0;
  double shift_delay_s = 0.25;  // drive torque is cut while a shift is in progress
  double brake_torque_front_nm = 2200.0;
  double brake_torque_rear_nm = 1400.0;
  double handbrake_torque_nm = 3000.0;  // rear wheels only
  double max_steer_angle_rad = 0.6;
  double drivetrain_efficiency = 0.9;
};

struct PhysicsParams {
  BodyParams body;
  SuspensionParams suspension;
  TyreParams tyre;
  DrivetrainParams drivetrain;
  double gravity_m_per_s2 = 9.81;
  double tick_dt_s = 0.001;  // the dt the dampers were clamped for
};

template <class V>
void for_each_field(PhysicsParams& p, V&& visit) {
  auto& b = p.body;
  visit("body.car_mass_kg", b.car_mass_kg);
  visit("body.wheel_mass_kg", b.wheel_mass_kg);
  visit_vec3("body.half_extents_m", b.half_extents_m, visit);
  visit_vec3("body.inertia_kg_m2", b.inertia_kg_m2, visit);
  for (int i = 0; i < kWheelCount; ++i) visit_vec3("body.mount_m[" + std::to_string(i) + "]", b.mount_m[i], visit);
  visit("body.drag_coefficient_n_s2_per_m2", b.drag_coefficient_n_s2_per_m2);
  auto& s = p.suspension;
  visit("suspension.rest_length_m", s.rest_length_m);
  visit("suspension.min_length_m", s.min_length_m);
  visit("suspension.max_length_m", s.max_length_m);
  visit("suspension.grounded_length_m", s.grounded_length_m);
  visit("suspension.elasticity_n_per_m", s.elasticity_n_per_m);
  visit("suspension.damper_n_s_per_m", s.damper_n_s_per_m);
  visit("suspension.compressed_elasticity_n_per_m", s.compressed_elasticity_n_per_m);
  visit("suspension.compressed_damper_n_s_per_m", s.compressed_damper_n_s_per_m);
  auto& t = p.tyre;
  visit("tyre.radius_m", t.radius_m);
  visit("tyre.contact_stiffness_n_per_m", t.contact_stiffness_n_per_m);
  visit("tyre.contact_damper_n_s_per_m", t.contact_damper_n_s_per_m);
  visit("tyre.friction_coefficient", t.friction_coefficient);
  visit("tyre.longitudinal_stiffness_n", t.longitudinal_stiffness_n);
  visit("tyre.cornering_stiffness_n_per_rad", t.cornering_stiffness_n_per_rad);
  visit("tyre.low_speed_m_per_s", t.low_speed_m_per_s);
  visit("tyre.spin_inertia_kg_m2", t.spin_inertia_kg_m2);
  auto& d = p.drivetrain;
  for (int i = 0; i < kMaxTorquePoints; ++i) {
    visit("drivetrain.torque_curve_rpm[" + std::to_string(i) + "]", d.torque_curve_rpm[i]);
    visit("drivetrain.torque_curve_nm[" + std::to_string(i) + "]", d.torque_curve_nm[i]);
  }
  visit("drivetrain.torque_point_count", d.torque_point_count);
  for (int i = 0; i < kMaxGears; ++i) visit("drivetrain.gear_ratios[" + std::to_string(i) + "]", d.gear_ratios[i]);
  visit("drivetrain.gear_count", d.gear_count);
  visit("drivetrain.reverse_ratio", d.reverse_ratio);
  visit("drivetrain.final_drive_ratio", d.final_drive_ratio);
  visit("drivetrain.idle_rpm", d.idle_rpm);
  visit("drivetrain.redline_rpm", d.redline_rpm);
  visit("drivetrain.shift_up_rpm", d.shift_up_rpm);
  visit("drivetrain.shift_down_rpm", d.shift_down_rpm);
  visit("drivetrain.shift_delay_s", d.shift_delay_s);
  visit("drivetrain.brake_torque_front_nm", d.brake_torque_front_nm);
  visit("drivetrain.brake_torque_rear_nm", d.brake_torque_rear_nm);
  visit("drivetrain.handbrake_torque_nm", d.handbrake_torque_nm);
  visit("drivetrain.max_steer_angle_rad", d.max_steer_angle_rad);
  visit("drivetrain.drivetrain_efficiency", d.drivetrain_efficiency);
  visit("gravity_m_per_s2", p.gravity_m_per_s2);
  visit("tick_dt_s", p.tick_dt_s);
}

}  // namespace tunesim
