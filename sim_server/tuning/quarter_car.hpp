#pragma once
// Linearised quarter car: sprung mass M/4 above, wheel mass below, suspension spring + damper
// between them, tyre contact spring + damper between wheel and ground. State
// x = (z_body, z_wheel, v_body, v_wheel), x' = A x with
//   A = [[0, I], [-Minv K, -Minv C]],  K = [[k, -k], [-k, k + kt]],  C = [[c, -c], [-c, c + ct]].
#include <complex>

#include <Eigen/Core>

namespace tunesim {

struct QuarterCar {
  double sprung_mass_kg = 0;           // car mass / 4
  double wheel_mass_kg = 0;
  double spring_n_per_m = 0;           // suspension spring k
  double damper_n_s_per_m = 0;         // suspension damper c
  double tyre_stiffness_n_per_m = 0;   // contact spring kt
  double tyre_damper_n_s_per_m = 0;    // contact damper ct
};

// The 4x4 state matrix A above (1/s).
Eigen::Matrix4d quarter_car_state_matrix(const QuarterCar& q);

// Undamped natural angular frequencies (rad/s), ascending: sqrt of the eigenvalues of Minv K.
Eigen::Vector2d quarter_car_undamped_omegas(const QuarterCar& q);

// RK4 amplification factor of one step for y' = lambda y, z = lambda dt:
// R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24; the step is stable when |R(z)| <= 1.
std::complex<double> rk4_amplification(std::complex<double> z);

// The RK4 stability region ends on the negative real axis at z = -2.785293563 and on the
// imaginary axis at |z| = 2 sqrt(2) = 2.828 (the seed's undamped bound dt 2 pi / period < 2.828).
constexpr double kRk4RealAxisLimit = -2.785293563405282;
constexpr double kNaiveUndampedBound = 2.8284271247461903;

}  // namespace tunesim
