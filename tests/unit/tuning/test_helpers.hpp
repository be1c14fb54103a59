#pragma once
// Shared fixtures for the tuning tests: a variant tuning with every designer parameter off its
// default, and paths into the source tree.
#include <string>

#include "sim_server/tuning/designer_params.hpp"

namespace tunesim::test {

inline std::string source_path(const std::string& relative) { return std::string(TUNESIM_SOURCE_DIR) + "/" + relative; }

// Every value differs from its default and the tuning is valid and stable.
inline DesignerParams variant_params() {
  DesignerParams p = default_designer_params();
  p.body = {1500, 15, 2.8, 1.55, 4.5, 1.9, 0.9, 0.12, 0.35};  // body underside 0.075 m above the road at rest
  p.suspension = {0.25, 0.45, 0.18, 0.33, 0.6, 0.7, 0.04, 6};
  p.tyre = {0.33, 250000, 0.4, 1.2, 65000, 55000, 1.5};
  auto& d = p.drivetrain;
  d.torque_curve_rpm = {1000, 2500, 4000, 5500, 7500};
  d.torque_curve_nm = {180, 280, 330, 300, 240};
  d.gear_ratios = {3.2, 2.1, 1.45, 1.05};
  d.reverse_ratio = 3.0;
  d.final_drive_ratio = 3.9;
  d.idle_rpm = 850;
  d.redline_rpm = 7400;
  d.shift_up_rpm = 6800;
  d.shift_down_rpm = 3000;
  d.shift_delay_s = 0.2;
  d.brake_torque_front_nm = 2700;
  d.brake_torque_rear_nm = 1600;
  d.handbrake_torque_nm = 3200;
  d.max_steer_angle_deg = 30;
  d.drivetrain_efficiency = 0.88;
  return p;
}

}  // namespace tunesim::test
