#include "sim_server/driver/path_follower.hpp"

#include <algorithm>
#include <cmath>
#include "sim_server/core/det_math.hpp"

namespace tunesim {

PathFollower::PathFollower(const Track& track, DriverSettings settings)
    : track_(track), settings_(settings) {}

double PathFollower::target_speed_at(double u_m) const { return corner_speed(track_.curvature_bank(u_m)); }

double PathFollower::corner_speed(const CurvatureBank& c) const {
  // Cornering speed from the curvature; a banked surface adds g tan(bank) of lateral capacity.
  const double k = std::abs(c.curvature_per_m);
  if (k < 1e-9) return settings_.max_speed_m_per_s;
  const double a = settings_.max_lateral_accel_m_per_s2 + 9.81 * det::tan(std::abs(c.bank_rad));
  return std::min(settings_.max_speed_m_per_s, std::sqrt(a / k));
}

double PathFollower::speed_limit_ahead(double u_m, double speed_m_per_s) const {
  // Slowest speed needed ahead, reachable with the braking deceleration a: the least of
  // sqrt(v_corner(u + d)^2 + 2 a d) over d = 0, 2, 4 ... m up to the braking distance + 10 m.
  const double a = settings_.braking_decel_m_per_s2;
  double target_speed = settings_.max_speed_m_per_s;
  const double horizon = speed_m_per_s * speed_m_per_s / (2 * a) + 10.0;
  // With a >= 0 that term does not decrease with d (every rounding is monotonic), so along a
  // stretch of equal curvature and bank only its first sample can lower the target: the others
  // are skipped (Track::curvature_bank says how far the stretch goes), which gives the same bits
  // as evaluating them all, at a fraction of the cost.
  const bool skip_equal = a >= 0;
  CurvatureBank last{std::nan(""), std::nan("")};
  double same_until_d = -1;  // samples before it equal the last one evaluated
  for (double d = 0; d <= horizon; d += 2.0) {
    if (skip_equal && d < same_until_d) continue;
    double same_for_m = 0;
    const CurvatureBank c = track_.curvature_bank(u_m + d, &same_for_m);
    same_until_d = d + same_for_m;
    if (skip_equal && c.curvature_per_m == last.curvature_per_m && std::abs(c.bank_rad) == std::abs(last.bank_rad)) continue;
    last = c;
    const double v_corner = corner_speed(c);
    target_speed = std::min(target_speed, std::sqrt(v_corner * v_corner + 2 * a * d));
  }
  return target_speed;
}

InputValues PathFollower::drive(const DriverObservation& obs) {
  InputValues in;
  if (!track_.is_loop()) {  // flat ground: hold a straight line along +x
    in.throttle = obs.speed_m_per_s < settings_.max_speed_m_per_s ? 0.5 : 0.0;
    return in;
  }
  // First call: find the car anywhere on the loop (cold start); then warm-start from the last u.
  if (!located_) {
    u_m_ = track_.project(obs.position_m).u_m;
    located_ = true;
  }
  const ClosestPoint cp = track_.closest_point(obs.position_m, u_m_, 0.0, 1e-6, 8);
  double du = cp.u_m - u_m_;
  const double L = track_.length_m();
  if (du > 0.5 * L) du -= L;
  if (du < -0.5 * L) du += L;
  progress_m_ += du;
  u_m_ = cp.u_m;

  const double speed = std::max(0.0, obs.speed_m_per_s);
  const double lookahead = settings_.lookahead_base_m + settings_.lookahead_per_speed_s * speed;
  const Vec3 target = track_.centreline(u_m_ + lookahead).position_m;
  const double dx_w = target.x() - obs.position_m.x(), dy_w = target.y() - obs.position_m.y();
  const double cy = det::cos(obs.yaw_rad), sy = det::sin(obs.yaw_rad);
  const double dx = cy * dx_w + sy * dy_w, dy = -sy * dx_w + cy * dy_w;
  const double curvature = 2 * dy / std::max(dx * dx + dy * dy, 1e-6);  // pure pursuit
  const double steer_angle = det::atan(settings_.wheelbase_m * curvature);
  in.steer = std::clamp(steer_angle / settings_.max_steer_angle_rad, -1.0, 1.0);

  const double target_speed = speed_limit_ahead(u_m_, speed);
  const double err = target_speed - speed;
  in.throttle = std::clamp(settings_.speed_gain * err, 0.0, 1.0);
  in.brake = std::clamp(-settings_.speed_gain * err, 0.0, 1.0);
  return in;
}

DriverObservation observe(const CarState& car) {
  DriverObservation o;
  o.position_m = car.chassis.position_m;
  const Vec3 fwd = car.chassis.orientation * Vec3::UnitX();
  o.yaw_rad = det::atan2(fwd.y(), fwd.x());
  o.speed_m_per_s = car.chassis.velocity_m_per_s.dot(fwd);
  return o;
}

}  // namespace tunesim
