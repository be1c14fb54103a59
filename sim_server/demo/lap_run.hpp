#pragma once
// One driven lap of a track in the library (no server): the path follower drives, and the run
// collects what a tuner looks at first.
#include <array>
#include <cstdint>

#include "sim_server/core/world.hpp"
#include "sim_server/physics/track.hpp"

namespace tunesim {

struct LapSummary {
  bool completed = false;
  double lap_time_s = 0;
  uint64_t ticks = 0;
  double max_speed_m_per_s = 0;
  std::array<double, kWheelCount> max_compression{};     // (max - L) / (max - min); > 1 past the bump stop
  std::array<double, kWheelCount> min_suspension_length_m{};
  std::array<double, kWheelCount> airborne_fraction{};
  uint32_t max_newton_iterations = 0;
  uint64_t newton_failures = 0;
  uint64_t damper_clamp_ticks = 0;   // ticks where the runtime damper clamp bound
  uint64_t outside_travel_ticks = 0;    // ticks that began with a wheel outside [min_length, max_length]
  uint64_t below_min_length_ticks = 0;  // ... with a wheel below min_length (on the bump stop)
  uint64_t above_max_length_ticks = 0;  // ... with a wheel beyond max_length (hanging)
  uint64_t gear_shifts = 0;
  uint64_t blocker_hits = 0;
  uint64_t grip_losses = 0;
};

// Drives from the start pose until one lap is done or max_time_s of sim time passed.
LapSummary drive_lap(const Track& track, const PhysicsParams& params, double max_time_s);

}  // namespace tunesim
