#include "sim_server/physics/suspension.hpp"

#include <algorithm>

namespace tunesim {

SuspensionForce suspension_force(const SuspensionParams& s, double limit_n_s_per_m, double length_m,
                                 double velocity_m_per_s) {
  SuspensionForce out;
  double damper = s.damper_n_s_per_m;
  double f = s.elasticity_n_per_m * (s.rest_length_m - length_m);
  if (length_m < s.min_length_m) {
    f += s.compressed_elasticity_n_per_m * (s.min_length_m - length_m);
    damper += s.compressed_damper_n_s_per_m;
    out.outside_travel = true;
  } else if (length_m > s.max_length_m) {
    f -= s.compressed_elasticity_n_per_m * (length_m - s.max_length_m);
    damper += s.compressed_damper_n_s_per_m;
    out.outside_travel = true;
  }
  out.requested_damper_n_s_per_m = damper;
  if (damper > limit_n_s_per_m) {
    damper = limit_n_s_per_m;
    out.clamped = true;
  }
  out.force_n = f - damper * velocity_m_per_s;
  return out;
}

double suspension_effective_mass_kg(const BodyParams& b) {
  const double quarter = 0.25 * b.car_mass_kg;
  return quarter * b.wheel_mass_kg / (quarter + b.wheel_mass_kg);
}

double static_suspension_length_m(const SuspensionParams& s, double load_n) {
  if (s.elasticity_n_per_m <= 0) return s.grounded_length_m;
  return std::clamp(s.rest_length_m - load_n / s.elasticity_n_per_m, s.min_length_m, s.max_length_m);
}

}  // namespace tunesim
