#pragma once
// What a manoeuvre run records: one sample per tick (after the tick) plus run totals. The
// metrics (metrics.hpp), the telemetry CSV and the plots are computed from it.
#include <array>
#include <cstdint>
#include <vector>

#include "sim_server/physics/car_params.hpp"

namespace tunesim {

struct TraceSample {
  double t_s = 0;                    // sim time at the end of the tick
  double speed_m_per_s = 0;          // forward (body x) speed
  double distance_m = 0;             // horizontal path length driven since the start
  double height_m = 0;               // centre of mass z
  double vertical_accel_m_per_s2 = 0;  // d(v_z)/dt over the tick
  double pitch_rad = 0;              // nose up positive
  double roll_rad = 0;               // right side down positive
  double yaw_rate_rad_per_s = 0;     // world z angular velocity
  std::array<double, kWheelCount> suspension_length_m{};
  std::array<double, kWheelCount> normal_force_n{};
  std::array<double, kWheelCount> slip_ratio{};
  std::array<uint8_t, kWheelCount> in_contact{};
  std::array<uint8_t, kWheelCount> sliding{};
  uint32_t max_newton_iterations = 0;  // over the wheels, this tick
  uint32_t grip_losses = 0;            // GripLost events this tick
};

struct Trace {
  double tick_dt_s = 0.001;
  double start_height_m = 0;         // centre of mass z before the first tick
  double start_speed_m_per_s = 0;
  std::vector<TraceSample> samples;
  bool lap_completed = false;
  double lap_time_s = 0;             // when lap_completed
  uint64_t damper_clamp_ticks = 0;   // CarCounters over the run
  uint32_t newton_failures = 0;
};

}  // namespace tunesim
