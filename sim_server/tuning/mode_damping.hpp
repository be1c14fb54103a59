#pragma once
// Damping ratio of each suspension mode as one mass on one spring and one damper,
//   zeta = c / (2 sqrt(k m)),
// with m the mass that mode really moves (the other mass is taken as fixed: the body is 30 times
// the wheel, the tyre much stiffer than the spring). These are the figures the damping factors
// are meant to set; the eigen analysis (stability.hpp) gives the coupled values beside them.
//   ride                   m = M/4   k = k_s           c = c_s             (= damping_factor)
//   wheel hop              m = m_w   k = k_s + k_t     c = c_s + c_t
//   body on the stop       m = M/4   k = k_s + k_c     c = c_s + c_c       (outside the travel)
//   wheel against the stop m = m_w   k = k_s + k_c     c = c_s + c_c       (wheel off the ground,
//                                                                           outside the travel)
// Outside the travel the physics applies both springs and the damper sum c_s + c_c, clamped to
// the suspension limit. The seed's compressed damper c_c = f 2 sqrt(k_c M/4) makes f the ratio of
// the quarter body on the compressed spring alone; on the wheel, which is what meets the stop, the
// same pair gives f sqrt(M / (4 m_w)) (4.38 for f = 0.8 with the default 1200 kg car, 10 kg wheels).
#include <string>
#include <vector>

#include "sim_server/tuning/designer_params.hpp"
#include "sim_server/tuning/solver.hpp"

namespace tunesim {

struct ModeDamping {
  std::string mode;                   // "ride", "wheel_hop", "body_on_stop", "wheel_against_stop"
  std::string moves;                  // which mass: "quarter body M/4", "wheel m_w"
  double mass_kg = 0;
  double stiffness_n_per_m = 0;
  double requested_damper_n_s_per_m = 0;  // from the factors, before the clamps
  double effective_damper_n_s_per_m = 0;  // what the physics applies
  double requested_ratio = 0;             // c_requested / (2 sqrt(k m))
  double effective_ratio = 0;             // c_effective / (2 sqrt(k m))
};

// The four modes above for a solved tuning (result.ok or forced; derived and clamps filled).
std::vector<ModeDamping> mode_damping(const DesignerParams& designer, const SolveResult& result);

// The compressed pair alone on the wheel: c_c / (2 sqrt(k_c m_w)) = f sqrt(M / (4 m_w)) (requested).
double compressed_pair_wheel_ratio(const DesignerParams& designer, const SolveResult& result);

}  // namespace tunesim
