#include "sim_server/tuning/quarter_car.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace tunesim {

Eigen::Matrix4d quarter_car_state_matrix(const QuarterCar& q) {
  const double ms = q.sprung_mass_kg, mw = q.wheel_mass_kg;
  const double k = q.spring_n_per_m, c = q.damper_n_s_per_m;
  const double kt = q.tyre_stiffness_n_per_m, ct = q.tyre_damper_n_s_per_m;
  Eigen::Matrix4d a = Eigen::Matrix4d::Zero();
  a(0, 2) = 1.0;
  a(1, 3) = 1.0;
  a(2, 0) = -k / ms;
  a(2, 1) = k / ms;
  a(2, 2) = -c / ms;
  a(2, 3) = c / ms;
  a(3, 0) = k / mw;
  a(3, 1) = -(k + kt) / mw;
  a(3, 2) = c / mw;
  a(3, 3) = -(c + ct) / mw;
  return a;
}

Eigen::Vector2d quarter_car_undamped_omegas(const QuarterCar& q) {
  Eigen::Matrix2d minv_k;
  minv_k << q.spring_n_per_m / q.sprung_mass_kg, -q.spring_n_per_m / q.sprung_mass_kg,
      -q.spring_n_per_m / q.wheel_mass_kg, (q.spring_n_per_m + q.tyre_stiffness_n_per_m) / q.wheel_mass_kg;
  Eigen::EigenSolver<Eigen::Matrix2d> solver(minv_k, /*computeEigenvectors=*/false);
  // Minv K is similar to a symmetric positive definite matrix: its eigenvalues are real, >= 0.
  Eigen::Vector2d omega;
  for (int i = 0; i < 2; ++i) omega[i] = std::sqrt(std::max(0.0, solver.eigenvalues()[i].real()));
  if (omega[0] > omega[1]) std::swap(omega[0], omega[1]);
  return omega;
}

std::complex<double> rk4_amplification(std::complex<double> z) {
  const std::complex<double> z2 = z * z;
  return 1.0 + z + z2 / 2.0 + z2 * z / 6.0 + z2 * z2 / 24.0;
}

}  // namespace tunesim
