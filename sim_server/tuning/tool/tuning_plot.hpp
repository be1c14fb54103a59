#pragma once
// tunesim-tune --plot: one PNG (gnuplot) with
//  - the RK4 stability region |R(z)| <= 1, R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24, in the z = lambda dt
//    plane (gnuplot draws the |R| = 1 contour from that formula), with every quarter-car mode of
//    the normal and compressed regimes, requested (before the damper clamps) and effective, and
//    the tyre tread modes (effective), conjugates mirrored;
//  - a zoom on the origin, where the slow body (ride) modes sit;
//  - the step response of the linear quarter car set down on the road (step_response.hpp): body
//    and wheel displacement over time, final values, the +-2 % band, overshoot and settle time.
#include <string>

#include "sim_server/plot/gnuplot_runner.hpp"
#include "sim_server/tuning/solver.hpp"
#include "sim_server/tuning/step_response.hpp"

namespace tunesim {

// The step response the plot shows: the effective normal regime at the tick dt, simulated for
// 8 / (slowest decay rate) seconds, clamped to [0.5, 60] s.
StepResponse tuning_step_response(const SolveResult& r, double gravity_m_per_s2);

// The gnuplot job (script + data files "modes.dat", "step.dat"). modes.dat has one block per
// series (gnuplot index 0..4: requested normal, effective normal, requested compressed,
// effective compressed, tread), one line per mode: z_re z_im |R(z)| label.
plot::GnuplotJob tuning_plot_job(const std::string& title, const SolveResult& r, double gravity_m_per_s2,
                                 int width_px, int height_px);

// Writes the PNG; the Error says what failed (run_gnuplot's).
Result<void> plot_tuning(const std::string& png_path, const std::string& title, const SolveResult& r,
                        double gravity_m_per_s2, int width_px, int height_px);

}  // namespace tunesim
