#pragma once
// Damper clamp: a damper c acting on an effective mass m_eff for one tick dt is limited to
// damper_limit_n_s_per_m(m_eff, dt) from sim_server/physics/clamp_limits.hpp, the rule the physics
// applies at run time (c dt / m_eff <= 1; the header there gives RK4's limit and the margin).
//   suspension dampers: m_eff = reduced mass of quarter sprung mass and wheel,
//                       (M/4 * m_w) / (M/4 + m_w), the mass the relative velocity sees;
//   tyre contact damper: m_eff = wheel mass (the ground does not move).
#include <string>

namespace tunesim {

struct DamperClamp {
  std::string parameter;             // "suspension.damper_n_s_per_m", ...
  double requested_n_s_per_m = 0;    // from the damping-factor formula
  double effective_mass_kg = 0;      // m_eff
  double limit_n_s_per_m = 0;        // damper_limit_n_s_per_m(m_eff, dt) = m_eff / dt
  double effective_n_s_per_m = 0;    // min(requested, limit)
  bool binds = false;                // requested > limit
};

// Reduced mass a b / (a + b) (kg).
double reduced_mass_kg(double a_kg, double b_kg);

DamperClamp clamp_damper(const std::string& parameter, double requested_n_s_per_m, double effective_mass_kg,
                         double dt_s);

}  // namespace tunesim
