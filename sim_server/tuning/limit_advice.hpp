#pragma once
// Advice for every limit that binds in a solved tuning: what it costs (requested against allowed,
// and the damping ratio of the mode it affects, mode_damping.hpp), how often it binds (always, or
// how many ticks of the standard lap when the caller drove one), and which designer parameter to
// change in which direction, with the value at which the limit stops binding.
//
// Thresholds, from the seed's formulas and the clamp c <= m_eff / dt (damper_clamp.hpp):
//   suspension damper   c_s = f 2 sqrt(k_s M/4) <= m_eff/dt  <=>  f <= (m_eff/dt) / (2 sqrt(k_s M/4))
//   compressed damper   c_c = f 2 sqrt(k_c M/4) <= m_eff/dt  <=>  f <= (m_eff/dt) / (2 sqrt(k_c M/4))
//   outside the travel  c_s + c_c <= m_eff/dt                <=>  f <= (m_eff/dt - c_s) / (2 sqrt(k_c M/4))
//   contact damper      c_t = f 2 sqrt(k_t m_w) <= m_w/dt    <=>  f <= (m_w/dt) / (2 sqrt(k_t m_w))
// Outside the travel the physics applies the clamped sum, so any compressed_damping_factor above
// the third threshold gives the same physics: lowering it there changes nothing.
#include <cstdint>
#include <string>
#include <vector>

#include "sim_server/tuning/clearance.hpp"
#include "sim_server/tuning/designer_params.hpp"
#include "sim_server/tuning/solver.hpp"

namespace tunesim {

// What one lap of the standard circuit showed (the caller drives it; the library has no track).
struct LapLimitUse {
  bool completed = false;
  double lap_time_s = 0;
  uint64_t ticks = 0;
  uint64_t damper_clamp_ticks = 0;      // ticks where the runtime suspension damper clamp bound
  uint64_t outside_travel_ticks = 0;    // ticks that began with a wheel outside [min_length, max_length]
  uint64_t below_min_length_ticks = 0;  // ... with a wheel below min_length (on the bump stop)
  uint64_t above_max_length_ticks = 0;  // ... with a wheel beyond max_length (hanging)
  double min_suspension_length_m = 0;   // shortest length any wheel reached
  uint64_t grip_losses = 0;
};

struct LimitAdvice {
  std::string limit;                 // clamp parameter, "stability...." or "body.ground_clearance_..."
  std::string summary;               // e.g. "compressed damper 10865 N s/m clamped to 9677 N s/m (89 %)"
  std::string how_often;             // always / on the lap: N of T ticks ...
  std::string cost;                  // the damping ratio it takes away, or what breaks
  std::vector<std::string> changes;  // "lower suspension.damping_factor below 0.47 (...)"
  std::string note;                  // what does not help, and why
};

// Every binding clamp, unstable mode, failing naive bound and the full-compression clearance when
// <= 0. lap may be null (not driven).
std::vector<LimitAdvice> advise_limits(const DesignerParams& designer, const SolveResult& result,
                                       const BodyClearance& clearance, const LapLimitUse* lap);

}  // namespace tunesim
