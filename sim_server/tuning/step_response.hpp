#pragma once
// Step response of the linear quarter car (quarter_car.hpp) set down on the road: at t = 0 both
// springs are at their unloaded length and at rest, then gravity pulls the body (M/4) and the
// wheel (m_w). Displacements are from that unloaded position, up positive, so they settle at
//   z_wheel = -(M/4 + m_w) g / kt,   z_body = z_wheel - (M/4) g / k.
// Integrated with RK4 at dt (the tick dt) in the normal regime (travel limits not applied).
// For the body, the slow mode dominates: with damping ratio zeta < 1 it overshoots by about
// exp(-zeta pi / sqrt(1 - zeta^2)) (16.3 % for zeta 0.5); the wheel hop mode is far faster.
#include <vector>

#include "sim_server/tuning/quarter_car.hpp"

namespace tunesim {

struct StepResponse {
  double dt_s = 0;                     // time step of the samples
  std::vector<double> time_s;          // sample times, every `stride` steps
  std::vector<double> body_m;          // body displacement
  std::vector<double> wheel_m;         // wheel displacement
  double body_final_m = 0, wheel_final_m = 0;  // the static solution above
  double body_peak_m = 0;              // the body's largest excursion (most negative displacement)
  double body_peak_time_s = 0;
  double body_overshoot = 0;           // (peak - final) / final, 0 when it never passes the final value
  double settle_band = 0.02;           // settle: |body - final| <= band |final| from then on
  double body_settle_time_s = -1;      // -1 when not settled within the simulated time
  double duration_s = 0;
};

// duration_s in (0, 60], dt_s in (0, 0.1], at most max_samples points kept (evenly strided).
StepResponse quarter_car_step_response(const QuarterCar& q, double gravity_m_per_s2, double dt_s, double duration_s,
                                       int max_samples = 2000);

}  // namespace tunesim
