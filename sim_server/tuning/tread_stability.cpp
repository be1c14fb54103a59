#include "sim_server/tuning/tread_stability.hpp"

#include <algorithm>
#include <cmath>
#include <complex>

#include "sim_server/physics/drivetrain.hpp"
#include "sim_server/physics/tyre.hpp"

namespace tunesim {
namespace {

TreadModeReport analyse(const std::string& name, double m, double k, double c, double speed, double sigma,
                        double dt_s) {
  TreadModeReport r;
  r.name = name;
  r.mass_kg = m;
  r.stiffness_n_per_m = k;
  r.damper_n_s_per_m = c;
  r.rolling_speed_m_per_s = speed;
  const double a = speed / sigma;
  const double half_trace = -0.5 * (c / m + a), det = k / m;
  const double disc = half_trace * half_trace - det;
  std::vector<std::complex<double>> lambdas;
  if (disc >= 0) {  // two real eigenvalues
    lambdas = {half_trace + std::sqrt(disc), half_trace - std::sqrt(disc)};
  } else {          // a complex pair, reported by its upper member
    lambdas = {std::complex<double>(half_trace, std::sqrt(-disc))};
  }
  r.stable = true;
  r.min_rk4_margin = 1.0;
  for (const auto& lambda : lambdas) {
    const ModeReport mode = mode_report(lambda, dt_s, name);
    r.stable = r.stable && mode.stable;
    r.min_rk4_margin = std::min(r.min_rk4_margin, mode.rk4_margin);
    if (r.modes.empty() || mode.max_stable_dt_s < r.max_stable_dt_s) r.max_stable_dt_s = mode.max_stable_dt_s;
    r.modes.push_back(mode);
  }
  return r;
}

}  // namespace

std::vector<TreadModeReport> analyse_tread_modes(const PhysicsParams& p, double dt_s) {
  const TreadCoefficients t = tread_coefficients(p, dt_s);
  const BrakeCoefficients b = brake_coefficients(p.tyre, dt_s);
  const double r2 = p.tyre.radius_m * p.tyre.radius_m;
  const double m_x = p.tyre.spin_inertia_kg_m2 / r2;
  const double m_y = 0.25 * p.body.car_mass_kg + p.body.wheel_mass_kg;
  const double k_x = kMaxLoadRatio * t.stiffness_x_n_per_m, k_y = kMaxLoadRatio * t.stiffness_y_n_per_m;
  const double c_x = t.damper_x.effective, c_y = t.damper_y.effective;
  const double sigma = t.relaxation_length_m, v = kTreadCheckSpeedMPerS;
  return {analyse("tread_longitudinal", m_x, k_x, c_x, 0.0, sigma, dt_s),
          analyse("tread_longitudinal_rolling", m_x, k_x, c_x, v, sigma, dt_s),
          analyse("tread_longitudinal_braked", m_x, k_x + b.stiffness_nm_per_rad / r2,
                  c_x + b.damper_nm_s_per_rad / r2, 0.0, sigma, dt_s),
          analyse("tread_lateral", m_y, k_y, c_y, 0.0, sigma, dt_s),
          analyse("tread_lateral_rolling", m_y, k_y, c_y, v, sigma, dt_s)};
}

}  // namespace tunesim
