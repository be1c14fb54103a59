#include "sim_server/tuning/stability.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "sim_server/core/math.hpp"

namespace tunesim {
namespace {

// Eigenvalues with |lambda| ascending, ties broken by imaginary part: a deterministic order.
bool slower(const std::complex<double>& a, const std::complex<double>& b) {
  if (std::abs(a) != std::abs(b)) return std::abs(a) < std::abs(b);
  return a.imag() < b.imag();
}

}  // namespace

double rk4_boundary_distance(std::complex<double> direction) {
  // Scan outwards in steps of 1e-3 (the region lies within |z| < 3), then bisect the first exit.
  constexpr double kStep = 1e-3;
  constexpr double kMaxRadius = 4.0;
  double inside = 0.0;
  for (double r = kStep; r <= kMaxRadius; r += kStep) {
    if (std::abs(rk4_amplification(r * direction)) > 1.0) {
      double lo = inside, hi = r;
      for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        (std::abs(rk4_amplification(mid * direction)) > 1.0 ? hi : lo) = mid;
      }
      return lo;
    }
    inside = r;
  }
  return kMaxRadius;
}

ModeReport mode_report(std::complex<double> lambda, double dt_s, const std::string& label) {
  ModeReport m;
  m.oscillatory = lambda.imag() > 0;
  m.label = label;
  m.eigenvalue_re_per_s = lambda.real();
  m.eigenvalue_im_per_s = lambda.imag();
  const std::complex<double> z = lambda * dt_s;
  m.z_re = z.real();
  m.z_im = z.imag();
  m.rk4_amplification = std::abs(rk4_amplification(z));
  m.rk4_margin = 1.0 - m.rk4_amplification;
  m.stable = m.rk4_amplification <= 1.0;
  const double magnitude = std::abs(lambda);
  m.natural_frequency_hz = magnitude / (2.0 * kPi);
  m.damped_frequency_hz = std::abs(lambda.imag()) / (2.0 * kPi);
  m.damping_ratio = magnitude > 0 ? -lambda.real() / magnitude : 0.0;
  m.max_stable_dt_s = magnitude > 0 ? rk4_boundary_distance(lambda / magnitude) / magnitude : 0.0;
  return m;
}

RegimeReport analyse_regime(const std::string& regime, const QuarterCar& q, double dt_s) {
  RegimeReport report;
  report.regime = regime;
  report.quarter_car = q;
  Eigen::EigenSolver<Eigen::Matrix4d> solver(quarter_car_state_matrix(q), /*computeEigenvectors=*/true);
  const auto& values = solver.eigenvalues();
  const auto& vectors = solver.eigenvectors();
  report.stable = true;
  report.min_rk4_margin = 1.0;
  report.max_stable_dt_s = 0.0;
  for (int i = 0; i < 4; ++i) {
    const std::complex<double> lambda = values[i];
    if (lambda.imag() < 0) continue;  // its conjugate carries the same mode
    const ModeReport m =
        mode_report(lambda, dt_s, std::abs(vectors(0, i)) >= std::abs(vectors(1, i)) ? "body" : "wheel");
    report.stable = report.stable && m.stable;
    report.min_rk4_margin = std::min(report.min_rk4_margin, m.rk4_margin);
    if (report.modes.empty() || m.max_stable_dt_s < report.max_stable_dt_s) report.max_stable_dt_s = m.max_stable_dt_s;
    report.modes.push_back(m);
  }
  std::sort(report.modes.begin(), report.modes.end(), [](const ModeReport& a, const ModeReport& b) {
    return slower({a.eigenvalue_re_per_s, a.eigenvalue_im_per_s}, {b.eigenvalue_re_per_s, b.eigenvalue_im_per_s});
  });
  const Eigen::Vector2d omegas = quarter_car_undamped_omegas(q);
  report.naive_bound_passes = true;
  for (int i = 0; i < 2; ++i) {
    UndampedModeReport u;
    u.omega_rad_per_s = omegas[i];
    u.frequency_hz = omegas[i] / (2.0 * kPi);
    u.omega_dt = omegas[i] * dt_s;
    u.passes = u.omega_dt < kNaiveUndampedBound;
    report.naive_bound_passes = report.naive_bound_passes && u.passes;
    report.undamped_modes.push_back(u);
  }
  return report;
}

void ride_mode(const QuarterCar& q, double& frequency_hz, double& damping_ratio) {
  Eigen::EigenSolver<Eigen::Matrix4d> solver(quarter_car_state_matrix(q), /*computeEigenvectors=*/false);
  std::vector<std::complex<double>> values(4);
  for (int i = 0; i < 4; ++i) values[i] = solver.eigenvalues()[i];
  std::sort(values.begin(), values.end(), slower);
  const std::complex<double> product = values[0] * values[1];
  const double omega_n = std::sqrt(std::abs(product.real()));
  frequency_hz = omega_n / (2.0 * kPi);
  damping_ratio = omega_n > 0 ? -(values[0] + values[1]).real() / (2.0 * omega_n) : 0.0;
}

}  // namespace tunesim
