#include "sim_server/tuning/step_response.hpp"

#include <algorithm>
#include <cmath>

namespace tunesim {

StepResponse quarter_car_step_response(const QuarterCar& q, double gravity_m_per_s2, double dt_s, double duration_s,
                                       int max_samples) {
  StepResponse r;
  r.dt_s = dt_s;
  r.duration_s = duration_s;
  const Eigen::Matrix4d a = quarter_car_state_matrix(q);
  const Eigen::Vector4d b(0, 0, -gravity_m_per_s2, -gravity_m_per_s2);  // gravity on both masses
  r.wheel_final_m = -(q.sprung_mass_kg + q.wheel_mass_kg) * gravity_m_per_s2 / q.tyre_stiffness_n_per_m;
  r.body_final_m = r.wheel_final_m - q.sprung_mass_kg * gravity_m_per_s2 / q.spring_n_per_m;
  const long steps = std::max(1L, std::lround(duration_s / dt_s));
  const long stride = std::max(1L, (steps + max_samples - 1) / std::max(1, max_samples - 1));
  auto f = [&](const Eigen::Vector4d& x) -> Eigen::Vector4d { return a * x + b; };
  Eigen::Vector4d x = Eigen::Vector4d::Zero();
  const double band = r.settle_band * std::abs(r.body_final_m);
  double last_outside_s = 0;
  bool ever_outside = false;
  for (long i = 0; i <= steps; ++i) {
    const double t = static_cast<double>(i) * dt_s;
    if (i % stride == 0 || i == steps) {
      r.time_s.push_back(t);
      r.body_m.push_back(x[0]);
      r.wheel_m.push_back(x[1]);
    }
    if (x[0] < r.body_peak_m) {
      r.body_peak_m = x[0];
      r.body_peak_time_s = t;
    }
    if (std::abs(x[0] - r.body_final_m) > band) {
      last_outside_s = t;
      ever_outside = true;
    }
    if (i == steps) break;
    const Eigen::Vector4d k1 = f(x);
    const Eigen::Vector4d k2 = f(x + 0.5 * dt_s * k1);
    const Eigen::Vector4d k3 = f(x + 0.5 * dt_s * k2);
    const Eigen::Vector4d k4 = f(x + dt_s * k3);
    x += dt_s / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  r.body_overshoot = std::max(0.0, (r.body_peak_m - r.body_final_m) / r.body_final_m);
  // Settled when the last sample outside the band is well before the end (not still ringing).
  const double settle = ever_outside ? last_outside_s + dt_s : 0.0;
  r.body_settle_time_s = settle < 0.9 * duration_s ? settle : -1;
  return r;
}

}  // namespace tunesim
