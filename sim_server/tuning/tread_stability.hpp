#pragma once
// RK4 stability of the tyre tread (sim_server/physics/tyre.hpp), which the quarter car does not
// contain. Per direction the tread is a spring k and damper c between the ground and the mass its
// force accelerates (I / r^2 for the longitudinal slip, where the spin is the fast degree of
// freedom; M/4 + m_w laterally), carried through the patch at the relaxation rate a = |v_x| / sigma:
//   m u' = -k e - c e',  e' = u - a e     (u the slip velocity, e the deflection)
//   A = [[-c/m, (c a - k)/m], [1, -a]]:   det A = k / m whatever a, trace = -(c/m + a).
// k is taken at kMaxLoadRatio x the static load, the stiffest the tread gets. Held by the brake
// (at rest) the wind-up spring and damper act on the same displacement: k + k_b / r^2,
// c + c_b / r^2. Rolling is checked at kTreadCheckSpeedMPerS.
#include <vector>

#include "sim_server/physics/car_params.hpp"
#include "sim_server/tuning/stability.hpp"

namespace tunesim {

constexpr double kTreadCheckSpeedMPerS = 100.0;  // 360 km/h, above any car this tool tunes

// Longitudinal at rest, rolling and braked; lateral at rest and rolling (in that order).
std::vector<TreadModeReport> analyse_tread_modes(const PhysicsParams& p, double dt_s);

}  // namespace tunesim
