#pragma once
// The tuning solver: designer parameters -> physics parameters, exactly as in the seed
//   rest length           = max_length / (1 - min_compression_ratio)
//   elasticity            = car_mass g / (4 (rest length - grounded length))
//   compressed elasticity = wheel_mass max_collision_speed^2 / max_penetration^2
//   damper                = damping_factor 2 sqrt(elasticity car_mass / 4)
//   compressed damper     = compressed_damping_factor 2 sqrt(compressed elasticity car_mass / 4)
//   contact damper        = contact_damping_factor 2 sqrt(contact_stiffness wheel_mass)
// then every damper clamped (damper_clamp.hpp) and the result checked for RK4 stability
// (stability.hpp). Outside [min_length, max_length] the physics applies both springs and both
// dampers (k + kc, c + cc, the damper sum clamped again each tick); the compressed regime of the
// report and the fourth clamp entry describe exactly that. Pure function: no clock, no randomness.
// compressed_damping_factor f is a damping ratio of the quarter body M/4 on the compressed spring
// alone; on the wheel, which is what meets the stop, the same pair is f sqrt(M / (4 m_w)) times
// critical (4.38 for the defaults); mode_damping.hpp gives the ratio of every mode.
#include <string>
#include <vector>

#include "sim_server/physics/car_params.hpp"
#include "sim_server/tuning/damper_clamp.hpp"
#include "sim_server/tuning/designer_params.hpp"
#include "sim_server/tuning/stability.hpp"
#include "sim_server/tuning/validation.hpp"

namespace tunesim {

constexpr double kGravityMPerS2 = 9.81;
constexpr double kDefaultTickDtS = 0.001;

// Intermediate quantities of the formulas, as the seed names them.
struct DerivedQuantities {
  double rest_length_m = 0;
  double static_compression_m = 0;       // rest length - grounded length
  double static_load_per_wheel_n = 0;    // car_mass g / 4
  double quarter_mass_kg = 0;            // car_mass / 4
  double suspension_reduced_mass_kg = 0; // (M/4 m_w) / (M/4 + m_w), m_eff of the suspension clamps
  double elasticity_n_per_m = 0;
  double compressed_elasticity_n_per_m = 0;
  double requested_damper_n_s_per_m = 0;             // before the clamp
  double requested_compressed_damper_n_s_per_m = 0;  // before the clamp
  double requested_contact_damper_n_s_per_m = 0;     // before the clamp
  double spin_inertia_kg_m2 = 0;         // 0.5 wheel_mass radius^2
};

struct SolveResult {
  bool ok = false;                       // physics is usable (valid, and stable or forced)
  bool forced = false;                   // unstable effective parameters, or a body below the road
                                         // at rest (clearance.hpp), accepted with force=true
  PhysicsParams physics;                 // every field filled when the input was valid
  DerivedQuantities derived;
  // damper, compressed damper, contact damper, and the outside-travel sum (requested = effective
  // damper + effective compressed damper, the value the physics clamps at run time).
  std::vector<DamperClamp> clamps;
  StabilityReport stability;
  std::vector<std::string> binding_limits;  // one line per clamp that binds / bound that fails
  std::vector<Error> errors;   // validation errors, or the unstable modes when refused
};

// Solves at tick dt (s). Invalid input: ok = false, errors filled, nothing else meaningful.
// Unstable effective parameters, or a body box below the road at rest: ok = false with errors
// naming the modes / the clearance parameters, unless force.
SolveResult solve(const DesignerParams& designer, double dt_s = kDefaultTickDtS, bool force = false);

}  // namespace tunesim
