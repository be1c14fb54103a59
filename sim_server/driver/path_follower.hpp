#pragma once
// A path-following driver: pure pursuit on the track's centre line with a curvature-based
// target speed profile. Turns the car's observed state into inputs, so a lap completes under
// any valid tuning. Deterministic (no hidden state but the lap progress it tracks).
#include "sim_server/physics/input.hpp"
#include "sim_server/core/math.hpp"
#include "sim_server/physics/car_state.hpp"
#include "sim_server/physics/track.hpp"

namespace tunesim {

struct DriverSettings {
  double lookahead_base_m = 6.0;        // pure pursuit lookahead at standstill
  double lookahead_per_speed_s = 0.45;  // plus this many seconds of travel
  double max_speed_m_per_s = 30.0;
  double max_lateral_accel_m_per_s2 = 6.0;   // cornering speed = sqrt(a / curvature)
  double braking_decel_m_per_s2 = 5.0;       // used to look ahead for slower corners
  double wheelbase_m = 2.6;
  double max_steer_angle_rad = 0.6;
  double speed_gain = 0.5;                   // throttle / brake per m/s of speed error
};

// What the driver sees (from STATE or the world).
struct DriverObservation {
  Vec3 position_m{0, 0, 0};
  double yaw_rad = 0;             // heading of the body x axis
  double speed_m_per_s = 0;       // forward speed
};

class PathFollower {
 public:
  PathFollower(const Track& track, DriverSettings settings = {});
  InputValues drive(const DriverObservation& obs);
  double progress_m() const { return progress_m_; }   // distance driven along the centreline
  bool lap_completed() const { return progress_m_ >= track_.length_m(); }
  double target_speed_at(double u_m) const;
  // The speed the driver aims for at u_m when driving at speed_m_per_s: the slowest corner
  // ahead within braking distance, plus what braking at braking_decel_m_per_s2 gains before it.
  double speed_limit_ahead(double u_m, double speed_m_per_s) const;

 private:
  double corner_speed(const CurvatureBank& c) const;  // target_speed_at from u's curvature and bank

  const Track& track_;
  DriverSettings settings_;
  double u_m_ = 0;          // last centreline parameter (warm start)
  bool located_ = false;    // u_m_ found by a cold projection on the first drive()
  double progress_m_ = 0;
};

DriverObservation observe(const CarState& car);

}  // namespace tunesim
