#pragma once
// Designer parameters: the human-facing settings a tuning file holds (SI units, names carry
// them). Ranges, defaults and descriptions live in one place, parameter_table.hpp; the solver
// (solver.hpp) turns these into PhysicsParams. Settings only: no runtime state here.
#include <vector>

namespace tunesim {

// Chassis size and mass; suspension mounts sit at (+-wheelbase/2, +-track_width/2,
// mount_height_above_com) in the body frame, so the centre of mass is centred.
struct BodyDesign {
  double car_mass_kg = 0;
  double wheel_mass_kg = 0;
  double wheelbase_m = 0;
  double track_width_m = 0;
  double body_length_m = 0;
  double body_width_m = 0;
  double body_height_m = 0;
  double mount_height_above_com_m = 0;
  double drag_coefficient_n_s2_per_m2 = 0;
  bool operator==(const BodyDesign&) const = default;
};

// Suspension as the seed's designer sees it: how far it travels, where the idle car sits,
// how much a bounce is absorbed, how far a hard hit may overshoot the travel.
struct SuspensionDesign {
  double min_compression_ratio = 0;   // rest length = max_length / (1 - ratio), ratio in [0, 1)
  double max_length_m = 0;
  double min_length_m = 0;            // bump stop; below it the compressed spring acts
  double grounded_length_m = 0;       // suspension length of the idle car
  double damping_factor = 0;          // 0 bouncy .. 1 critically damped body
  double compressed_damping_factor = 0;
  double max_penetration_m = 0;       // overshoot past the travel at max_collision_speed
  double max_collision_speed_m_per_s = 0;
  bool operator==(const SuspensionDesign&) const = default;
};

struct TyreDesign {
  double radius_m = 0;
  double contact_stiffness_n_per_m = 0;
  double contact_damping_factor = 0;  // contact damper = factor * 2 sqrt(stiffness * wheel mass)
  double friction_coefficient = 0;
  double longitudinal_stiffness_n = 0;
  double cornering_stiffness_n_per_rad = 0;
  double low_speed_m_per_s = 0;
  bool operator==(const TyreDesign&) const = default;
};

struct DrivetrainDesign {
  std::vector<double> torque_curve_rpm;  // strictly increasing, 2..12 points
  std::vector<double> torque_curve_nm;   // same count as torque_curve_rpm
  std::vector<double> gear_ratios;       // forward gears, strictly decreasing, 1..8
  double reverse_ratio = 0;
  double final_drive_ratio = 0;
  double idle_rpm = 0;
  double redline_rpm = 0;
  double shift_up_rpm = 0;
  double shift_down_rpm = 0;
  double shift_delay_s = 0;
  double brake_torque_front_nm = 0;
  double brake_torque_rear_nm = 0;
  double handbrake_torque_nm = 0;
  double max_steer_angle_deg = 0;
  double drivetrain_efficiency = 0;
  bool operator==(const DrivetrainDesign&) const = default;
};

struct DesignerParams {
  BodyDesign body;
  SuspensionDesign suspension;
  TyreDesign tyre;
  DrivetrainDesign drivetrain;
  bool operator==(const DesignerParams&) const = default;
};

// Every parameter at its default from parameter_table().
DesignerParams default_designer_params();

}  // namespace tunesim
