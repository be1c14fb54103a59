#pragma once
// Stability report of a tuning at a tick dt: eigenvalues of the linearised quarter car
// (quarter_car.hpp) for the normal regime (suspension spring + damper) and the compressed regime
// (outside the travel: suspension + compressed spring, suspension + compressed damper), each
// checked against the RK4 stability region |R(lambda dt)| <= 1,
// beside the seed's naive undamped bound dt 2 pi / period < 2.828 for comparison.
#include <string>
#include <vector>

#include "sim_server/tuning/quarter_car.hpp"

namespace tunesim {

// One eigenvalue (for a complex pair, the one with positive imaginary part).
struct ModeReport {
  std::string label;                // "body" or "wheel": whose displacement dominates the eigenvector
  bool oscillatory = false;         // complex pair (true) or real, overdamped eigenvalue (false)
  double eigenvalue_re_per_s = 0;   // lambda
  double eigenvalue_im_per_s = 0;
  double z_re = 0;                  // z = lambda dt
  double z_im = 0;
  double rk4_amplification = 0;     // |R(z)|
  double rk4_margin = 0;            // 1 - |R(z)|; >= 0 is stable
  double natural_frequency_hz = 0;  // |lambda| / 2 pi
  double damped_frequency_hz = 0;   // |Im lambda| / 2 pi
  double damping_ratio = 0;         // -Re lambda / |lambda|
  bool stable = false;              // |R(z)| <= 1
  double max_stable_dt_s = 0;       // largest dt with |R(lambda dt')| <= 1 for all dt' <= it
};

// The seed's bound for one undamped mode (eigenvalue of Minv K, damping ignored).
struct UndampedModeReport {
  double omega_rad_per_s = 0;
  double frequency_hz = 0;
  double omega_dt = 0;              // dt 2 pi / period
  bool passes = false;              // omega_dt < 2.828
};

struct RegimeReport {
  std::string regime;               // "normal" or "compressed"
  QuarterCar quarter_car;           // the linear system analysed
  std::vector<ModeReport> modes;    // sorted by |lambda| ascending
  std::vector<UndampedModeReport> undamped_modes;  // the naive bound, ascending
  double min_rk4_margin = 0;
  double max_stable_dt_s = 0;       // smallest max_stable_dt_s of the modes
  bool stable = false;              // every mode inside the RK4 region
  bool naive_bound_passes = false;  // every undamped mode under 2.828
};

// Both regimes for one parameter set (requested = before damper clamps, effective = after).
struct ParameterSetStability {
  RegimeReport normal;
  RegimeReport compressed;
  bool stable = false;
};

// One mode of a tyre tread (tread_stability.hpp): a mass on the tread spring and damper, rolling at
// a speed (the relaxation rate |v_x| / sigma), or held by the brake as well.
struct TreadModeReport {
  std::string name;                  // "tread_longitudinal", "..._rolling", "..._braked", "tread_lateral", ...
  double mass_kg = 0;                // the mass the tread force accelerates
  double stiffness_n_per_m = 0;      // tread spring at kMaxLoadRatio x the static load (+ brake)
  double damper_n_s_per_m = 0;       // effective (clamped) tread damper (+ brake)
  double rolling_speed_m_per_s = 0;
  std::vector<ModeReport> modes;
  double min_rk4_margin = 0;
  double max_stable_dt_s = 0;
  bool stable = false;
};

struct StabilityReport {
  double tick_dt_s = 0;
  ParameterSetStability requested;
  ParameterSetStability effective;
  // Body (ride) mode of the effective normal regime, from the two slowest eigenvalues a, b:
  // omega_n = sqrt(a b), zeta = -(a + b) / (2 omega_n) (exact for a complex pair; > 1 if overdamped).
  double ride_frequency_hz = 0;
  double ride_damping_ratio = 0;
  std::vector<TreadModeReport> tread;  // the tyre treads' modes (effective dampers)
  bool tread_stable = false;
};

// Largest s such that |R(s w)| <= 1 for every s' in (0, s], w a unit direction (|w| = 1):
// the distance from 0 to the RK4 region boundary along w (2.785 on -1, 2.828 on +-i).
double rk4_boundary_distance(std::complex<double> direction);

// The report of one eigenvalue lambda (1/s) at dt, labelled `label`.
ModeReport mode_report(std::complex<double> lambda, double dt_s, const std::string& label);

// Eigen analysis of one regime at dt.
RegimeReport analyse_regime(const std::string& regime, const QuarterCar& q, double dt_s);

// Ride frequency (Hz) and damping ratio of the body mode of q, as described above.
void ride_mode(const QuarterCar& q, double& frequency_hz, double& damping_ratio);

}  // namespace tunesim
