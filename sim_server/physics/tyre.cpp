#include "sim_server/physics/tyre.hpp"

#include <algorithm>
#include <cmath>

namespace tunesim {

TreadCoefficients tread_coefficients(const PhysicsParams& p, double dt_s) {
  const TyreParams& t = p.tyre;
  TreadCoefficients c;
  c.relaxation_length_m = kRelaxationLengthPerRadius * t.radius_m;
  c.stiffness_x_n_per_m = t.longitudinal_stiffness_n / c.relaxation_length_m;
  c.stiffness_y_n_per_m = t.cornering_stiffness_n_per_rad / c.relaxation_length_m;
  c.static_load_n = (0.25 * p.body.car_mass_kg + p.body.wheel_mass_kg) * p.gravity_m_per_s2;
  c.friction_coefficient = t.friction_coefficient;
  const double spin_mass_kg = t.spin_inertia_kg_m2 / (t.radius_m * t.radius_m);
  const double lateral_mass_kg = 0.25 * p.body.car_mass_kg + p.body.wheel_mass_kg;
  c.damper_x = check_damper(t.longitudinal_stiffness_n / t.low_speed_m_per_s, spin_mass_kg, dt_s);
  c.damper_y = check_damper(t.cornering_stiffness_n_per_rad / t.low_speed_m_per_s, lateral_mass_kg, dt_s);
  return c;
}

double tread_load_ratio(const TreadCoefficients& c, double normal_n) {
  return std::min(normal_n / c.static_load_n, kMaxLoadRatio);
}

TreadForce tread_force(const TreadCoefficients& c, double normal_n, double vx_m_per_s, double ux_m_per_s,
                       double uy_m_per_s, double ex_m, double ey_m) {
  TreadForce f;
  const double load = tread_load_ratio(c, normal_n), mu_n = c.friction_coefficient * normal_n;
  const double rolling_rate = std::abs(vx_m_per_s) / c.relaxation_length_m;
  f.ex_rate = ux_m_per_s - rolling_rate * ex_m;
  f.ey_rate = uy_m_per_s - rolling_rate * ey_m;
  f.fx_n = -load * c.stiffness_x_n_per_m * ex_m - c.damper_x.effective * f.ex_rate;
  f.fy_n = -load * c.stiffness_y_n_per_m * ey_m - c.damper_y.effective * f.ey_rate;
  const double mag2 = f.fx_n * f.fx_n + f.fy_n * f.fy_n;
  if (mag2 > mu_n * mu_n) {
    const double scale = mu_n / std::sqrt(mag2);
    f.fx_n *= scale;
    f.fy_n *= scale;
    f.sliding = mu_n > 0;
  }
  return f;
}

void release_tread(const TreadCoefficients& c, double normal_n, double& ex_m, double& ey_m) {
  if (normal_n <= 0) {
    ex_m = ey_m = 0;
    return;
  }
  const double load = tread_load_ratio(c, normal_n), mu_n = c.friction_coefficient * normal_n;
  const double fx = load * c.stiffness_x_n_per_m * ex_m, fy = load * c.stiffness_y_n_per_m * ey_m;
  const double mag2 = fx * fx + fy * fy;
  if (mag2 <= mu_n * mu_n) return;
  const double scale = mu_n / std::sqrt(mag2);
  ex_m *= scale;
  ey_m *= scale;
}

double tyre_normal_force_n(const TyreParams& t, double contact_damper_n_s_per_m, double penetration_m,
                           double normal_velocity_m_per_s) {
  return std::max(0.0, t.contact_stiffness_n_per_m * penetration_m - contact_damper_n_s_per_m * normal_velocity_m_per_s);
}

void tread_deflection_for_force(const TreadCoefficients& c, double normal_n, double force_x_n, double force_y_n,
                                double& ex_m, double& ey_m) {
  const double load = tread_load_ratio(c, normal_n);
  ex_m = -force_x_n / (load * c.stiffness_x_n_per_m);
  ey_m = -force_y_n / (load * c.stiffness_y_n_per_m);
}

}  // namespace tunesim
