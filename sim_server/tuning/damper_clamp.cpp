#include "sim_server/tuning/damper_clamp.hpp"

#include <algorithm>

#include "sim_server/physics/clamp_limits.hpp"

namespace tunesim {

double reduced_mass_kg(double a_kg, double b_kg) { return a_kg * b_kg / (a_kg + b_kg); }

DamperClamp clamp_damper(const std::string& parameter, double requested_n_s_per_m, double effective_mass_kg,
                         double dt_s) {
  DamperClamp c;
  c.parameter = parameter;
  c.requested_n_s_per_m = requested_n_s_per_m;
  c.effective_mass_kg = effective_mass_kg;
  c.limit_n_s_per_m = damper_limit_n_s_per_m(effective_mass_kg, dt_s);  // shared with the physics
  c.binds = requested_n_s_per_m > c.limit_n_s_per_m;
  c.effective_n_s_per_m = std::min(requested_n_s_per_m, c.limit_n_s_per_m);
  return c;
}

}  // namespace tunesim
