#pragma once
// Suspension strut between a body mount and the wheel centre, along the body -z axis.
//   f_s = k (rest - L) - c L'                          inside [min_length_m, max_length_m]
//   f_s += k_c (min - L), c += c_c      for L < min   (bump stop)
//   f_s -= k_c (L - max), c += c_c      for L > max   (droop stop)
// f_s > 0 pushes the wheel away from the mount (and the mount away from the wheel). The summed
// damper is clamped to damper_limit_n_s_per_m(reduced mass of quarter car and wheel, dt).
#include "sim_server/physics/car_params.hpp"
#include "sim_server/physics/clamp_limits.hpp"

namespace tunesim {

struct SuspensionForce {
  double force_n = 0;
  bool outside_travel = false;
  bool clamped = false;
  double requested_damper_n_s_per_m = 0;
};

// limit_n_s_per_m: the largest damper allowed (clamp_limits.hpp).
SuspensionForce suspension_force(const SuspensionParams& s, double limit_n_s_per_m, double length_m,
                                 double velocity_m_per_s);

// Reduced mass (kg) the suspension damper acts on: (M/4 m_w) / (M/4 + m_w).
double suspension_effective_mass_kg(const BodyParams& b);

// Length (m) at which the spring carries load_n inside the travel: rest - load / k, kept in
// [min, max]. For the quarter-car weight M g / 4 it is the grounded length (k = M g / (4 (rest - grounded))).
double static_suspension_length_m(const SuspensionParams& s, double load_n);

}  // namespace tunesim
