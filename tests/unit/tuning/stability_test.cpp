// Stability classification: RK4 amplification, quarter-car eigenvalues, the naive bound's blind
// spot (an overdamped wheel mode), damper clamps, refusing unstable tunings.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "sim_server/tuning/quarter_car.hpp"
#include "sim_server/tuning/solver.hpp"
#include "sim_server/tuning/stability.hpp"
#include "test_helpers.hpp"

namespace tunesim {
namespace {

using cd = std::complex<double>;

TEST(Rk4Region, AmplificationIsTheFourthOrderTaylorPolynomial) {
  EXPECT_NEAR(std::abs(rk4_amplification(cd(-1, 0)) - cd(0.375, 0)), 0, 1e-15);
  EXPECT_NEAR(std::abs(rk4_amplification(cd(0, 0)) - cd(1, 0)), 0, 1e-15);
  const cd z(0.1, -0.2);
  EXPECT_NEAR(std::abs(rk4_amplification(z) - (1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0)), 0,
              1e-15);
}

TEST(Rk4Region, BoundaryOnTheAxes) {
  EXPECT_NEAR(std::abs(rk4_amplification(cd(kRk4RealAxisLimit, 0))), 1.0, 1e-12);
  EXPECT_NEAR(std::abs(rk4_amplification(cd(0, kNaiveUndampedBound))), 1.0, 1e-12);
  EXPECT_LT(std::abs(rk4_amplification(cd(-2.78, 0))), 1.0);
  EXPECT_GT(std::abs(rk4_amplification(cd(-2.79, 0))), 1.0);
  EXPECT_LT(std::abs(rk4_amplification(cd(0, 2.82))), 1.0);
  EXPECT_GT(std::abs(rk4_amplification(cd(0, 2.84))), 1.0);
  EXPECT_NEAR(rk4_boundary_distance(cd(-1, 0)), -kRk4RealAxisLimit, 1e-9);
  EXPECT_NEAR(rk4_boundary_distance(cd(0, 1)), kNaiveUndampedBound, 1e-9);
}

// det(lambda^2 M + lambda C + K) = 0 for every eigenvalue of the state matrix.
double characteristic_residual(const QuarterCar& q, cd lambda) {
  const cd a = lambda * lambda * q.sprung_mass_kg + lambda * q.damper_n_s_per_m + q.spring_n_per_m;
  const cd d = lambda * lambda * q.wheel_mass_kg + lambda * (q.damper_n_s_per_m + q.tyre_damper_n_s_per_m) +
               q.spring_n_per_m + q.tyre_stiffness_n_per_m;
  const cd b = -(lambda * q.damper_n_s_per_m + q.spring_n_per_m);
  const cd det = a * d - b * b;
  const double scale = std::abs(a * d) + std::abs(b * b);
  return std::abs(det) / scale;
}

TEST(QuarterCarModes, EigenvaluesSolveTheCharacteristicEquation) {
  const SolveResult r = solve(test::variant_params());
  ASSERT_TRUE(r.ok);
  for (const RegimeReport* regime : {&r.stability.effective.normal, &r.stability.effective.compressed}) {
    int eigenvalue_count = 0;
    for (const auto& m : regime->modes) {
      EXPECT_LT(characteristic_residual(regime->quarter_car, cd(m.eigenvalue_re_per_s, m.eigenvalue_im_per_s)), 1e-9);
      eigenvalue_count += m.oscillatory ? 2 : 1;
      const double dt = r.stability.tick_dt_s;
      EXPECT_DOUBLE_EQ(m.rk4_amplification, std::abs(rk4_amplification(cd(m.z_re, m.z_im))));
      EXPECT_DOUBLE_EQ(m.z_re, m.eigenvalue_re_per_s * dt);
      EXPECT_DOUBLE_EQ(m.rk4_margin, 1.0 - m.rk4_amplification);
      EXPECT_NEAR(std::abs(rk4_amplification(cd(m.eigenvalue_re_per_s, m.eigenvalue_im_per_s) * m.max_stable_dt_s)),
                  1.0, 1e-6);
    }
    EXPECT_EQ(eigenvalue_count, 4) << regime->regime;
  }
}

TEST(QuarterCarModes, RideModeMatchesTheSprungMassOnSeriesSprings) {
  // Body on the suspension spring in series with the tyre: f ~ sqrt(k kt / (k + kt) / (M/4)) / 2 pi;
  // damping factor d gives a body damping ratio near d (exact on rigid ground). Defaults, by hand:
  // k = 14,715 N/m (formulas_test.cpp), kt = 200,000 N/m, so k kt / (k + kt) = 2.943e9 / 214,715
  // = 13,706.54 N/m; / (1200 / 4 = 300 kg) = 45.6885 s^-2; sqrt = 6.7593 rad/s; / 2 pi = 1.0758 Hz.
  const DesignerParams d = default_designer_params();
  const SolveResult r = solve(d);
  ASSERT_TRUE(r.ok);
  const double f = 1.0757799422480985;
  EXPECT_NEAR(r.stability.ride_frequency_hz, f, 0.05 * f);
  EXPECT_NEAR(r.stability.ride_damping_ratio, d.suspension.damping_factor, 0.06);
  EXPECT_EQ(r.stability.effective.normal.modes.front().label, "body");
  EXPECT_TRUE(r.stability.effective.normal.modes.front().oscillatory);

  DesignerParams bouncy = d;
  bouncy.suspension.damping_factor = 0.1;
  EXPECT_NEAR(solve(bouncy).stability.ride_damping_ratio, 0.1, 0.03);
}

TEST(StabilityClassification, DataTuningsOtherThanTheUnstableOneAreStable) {
  const SolveResult r = solve(default_designer_params());
  ASSERT_TRUE(r.ok);
  EXPECT_TRUE(r.stability.requested.stable);
  EXPECT_TRUE(r.stability.effective.stable);
  EXPECT_TRUE(r.stability.effective.normal.naive_bound_passes);
  EXPECT_GT(r.stability.effective.compressed.min_rk4_margin, 0);
  EXPECT_FALSE(r.forced);
  ASSERT_EQ(r.binding_limits.size(), 1u);  // only the run-time clamp of the summed dampers outside the travel
  EXPECT_NE(r.binding_limits[0].find("suspension.outside_travel_damper_n_s_per_m"), std::string::npos);
}

TEST(StabilityClassification, RegimesAreTheSystemsThePhysicsIntegrates) {
  const SolveResult r = solve(test::variant_params());
  ASSERT_TRUE(r.ok);
  const auto& s = r.physics.suspension;
  const QuarterCar& normal = r.stability.effective.normal.quarter_car;
  const QuarterCar& compressed = r.stability.effective.compressed.quarter_car;
  EXPECT_EQ(normal.sprung_mass_kg, 1500.0 / 4);
  EXPECT_EQ(normal.wheel_mass_kg, 15.0);
  EXPECT_EQ(normal.spring_n_per_m, s.elasticity_n_per_m);
  EXPECT_EQ(normal.damper_n_s_per_m, s.damper_n_s_per_m);
  EXPECT_EQ(normal.tyre_stiffness_n_per_m, r.physics.tyre.contact_stiffness_n_per_m);
  EXPECT_EQ(normal.tyre_damper_n_s_per_m, r.physics.tyre.contact_damper_n_s_per_m);
  EXPECT_EQ(compressed.spring_n_per_m, s.elasticity_n_per_m + s.compressed_elasticity_n_per_m);
  const double limit = r.derived.suspension_reduced_mass_kg / r.physics.tick_dt_s;
  EXPECT_EQ(compressed.damper_n_s_per_m, std::min(s.damper_n_s_per_m + s.compressed_damper_n_s_per_m, limit));
  EXPECT_EQ(r.stability.requested.compressed.quarter_car.damper_n_s_per_m,
            r.derived.requested_damper_n_s_per_m + r.derived.requested_compressed_damper_n_s_per_m);
}

// Light wheel, full damping, fast collisions: the requested compressed damper puts the wheel's
// relative motion on a real eigenvalue far left of -2.785/dt. The naive undamped bound looks only
// at the springs and passes; RK4 would blow up. The damper clamp brings it back inside.
DesignerParams overdamped_wheel_params() {
  DesignerParams p = default_designer_params();
  p.body.wheel_mass_kg = 2;
  p.suspension.damping_factor = 1.0;
  p.suspension.compressed_damping_factor = 1.0;
  p.suspension.max_collision_speed_m_per_s = 10;
  return p;
}

TEST(StabilityClassification, OverdampedWheelModeThatTheNaiveBoundMisses) {
  const SolveResult r = solve(overdamped_wheel_params());
  ASSERT_TRUE(r.ok) << (r.errors.empty() ? "" : r.errors[0].message);
  const RegimeReport& requested = r.stability.requested.compressed;
  EXPECT_TRUE(requested.naive_bound_passes);
  EXPECT_FALSE(requested.stable);
  EXPECT_FALSE(r.stability.requested.stable);
  bool found_overdamped_unstable = false;
  for (const auto& m : requested.modes) {
    if (!m.oscillatory && !m.stable) {
      found_overdamped_unstable = true;
      EXPECT_LT(m.z_re, kRk4RealAxisLimit);
      EXPECT_LT(m.z_re, -4.0);  // far left, not a borderline case
      EXPECT_EQ(m.label, "wheel");
      EXPECT_DOUBLE_EQ(m.z_im, 0.0);
    }
  }
  EXPECT_TRUE(found_overdamped_unstable);
  // After the clamp every mode is stable, so solve accepts without force.
  EXPECT_TRUE(r.stability.effective.stable);
  EXPECT_TRUE(r.stability.effective.compressed.naive_bound_passes);
  EXPECT_FALSE(r.forced);
  bool reported = false;
  for (const auto& l : r.binding_limits) reported = reported || l.find("requested compressed wheel mode unstable") == 0;
  EXPECT_TRUE(reported);
}

TEST(StabilityClassification, StiffCompressedSpringIsUnstableAndRefused) {
  DesignerParams p = default_designer_params();
  p.suspension.max_penetration_m = 0.002;
  p.suspension.max_collision_speed_m_per_s = 15;
  const SolveResult r = solve(p);
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.stability.effective.stable);
  EXPECT_TRUE(r.stability.effective.normal.stable);
  EXPECT_FALSE(r.stability.effective.compressed.stable);
  EXPECT_FALSE(r.stability.effective.compressed.naive_bound_passes);
  ASSERT_FALSE(r.errors.empty());
  EXPECT_EQ(r.errors[0].field, "stability.effective.compressed.wheel");
  EXPECT_NE(r.errors[0].message.find("max_penetration_m"), std::string::npos);

  const SolveResult forced = solve(p, kDefaultTickDtS, true);
  EXPECT_TRUE(forced.ok);
  EXPECT_TRUE(forced.forced);
  EXPECT_TRUE(forced.errors.empty());
  EXPECT_GT(forced.physics.suspension.compressed_elasticity_n_per_m, 5e8);

  // A ten times smaller tick brings the wheel mode back inside the region.
  const SolveResult fine = solve(p, 0.0001);
  EXPECT_TRUE(fine.ok);
  EXPECT_TRUE(fine.stability.effective.stable);
}

TEST(StabilityClassification, UndampedWheelModeFlipsAtTheImaginaryAxisBound) {
  // No damping anywhere: the wheel mode sits on the imaginary axis, where the RK4 region and the
  // naive bound agree: stable for omega dt = 2.7, unstable for omega dt = 2.9.
  DesignerParams p = default_designer_params();
  p.tyre.contact_damping_factor = 0.0;
  p.suspension.damping_factor = 0.0;
  p.suspension.compressed_damping_factor = 0.0;
  p.tyre.contact_stiffness_n_per_m = 1e7;
  const double omega = solve(p).stability.effective.normal.undamped_modes[1].omega_rad_per_s;
  ASSERT_GT(omega, 900.0);
  const SolveResult inside = solve(p, 2.7 / omega);
  const SolveResult outside = solve(p, 2.9 / omega);
  ASSERT_TRUE(inside.ok);
  EXPECT_TRUE(inside.stability.effective.normal.stable);
  EXPECT_TRUE(inside.stability.effective.normal.naive_bound_passes);
  EXPECT_FALSE(outside.ok);
  EXPECT_FALSE(outside.stability.effective.normal.stable);
  EXPECT_FALSE(outside.stability.effective.normal.naive_bound_passes);
  EXPECT_EQ(outside.errors.at(0).field, "stability.effective.normal.wheel");
}

TEST(DamperClamp, BindsWithFullDampingAndTwoKilogramWheel) {
  DesignerParams p = default_designer_params();
  p.body.wheel_mass_kg = 2;
  p.suspension.damping_factor = 1.0;
  const double dt = 0.001;
  const SolveResult r = solve(p, dt);
  ASSERT_TRUE(r.ok);
  ASSERT_EQ(r.clamps.size(), 4u);
  const DamperClamp& c = r.clamps[0];
  EXPECT_EQ(c.parameter, "suspension.damper_n_s_per_m");
  const double m_eff = 300.0 * 2.0 / 302.0;
  EXPECT_NEAR(c.effective_mass_kg, m_eff, 1e-12);
  EXPECT_NEAR(c.requested_n_s_per_m, 2 * std::sqrt(r.physics.suspension.elasticity_n_per_m * 300.0), 1e-9);
  EXPECT_TRUE(c.binds);
  EXPECT_GT(c.requested_n_s_per_m, c.limit_n_s_per_m);
  EXPECT_NEAR(c.limit_n_s_per_m, m_eff / dt, 1e-9);
  EXPECT_DOUBLE_EQ(r.physics.suspension.damper_n_s_per_m, c.limit_n_s_per_m);
  EXPECT_LE(r.physics.suspension.damper_n_s_per_m * dt / m_eff, 1.0);
  ASSERT_FALSE(r.binding_limits.empty());
  EXPECT_NE(r.binding_limits[0].find("suspension.damper_n_s_per_m"), std::string::npos);
  // Relative velocity under the clamped damper alone: one RK4 step multiplies it by R(-c dt / m_eff),
  // which stays in [0, 1]: it decays without changing sign.
  const double factor = rk4_amplification(cd(-r.physics.suspension.damper_n_s_per_m * dt / m_eff, 0)).real();
  EXPECT_GE(factor, 0.0);
  EXPECT_LE(factor, 1.0);
  // Explicit-Euler view of the same rule: 1 - c dt / m_eff >= 0.
  EXPECT_GE(1.0 - r.physics.suspension.damper_n_s_per_m * dt / m_eff, -1e-15);
}

TEST(DamperClamp, EffectiveDampersNeverExceedTheLimitAcrossASweep) {
  for (double wheel : {1.0, 2.0, 5.0, 10.0, 30.0, 60.0}) {
    for (double factor : {0.0, 0.3, 0.7, 1.0}) {
      for (double dt : {0.0005, 0.001, 0.002, 0.005}) {
        DesignerParams p = default_designer_params();
        p.body.wheel_mass_kg = wheel;
        p.suspension.damping_factor = factor;
        p.suspension.compressed_damping_factor = factor;
        p.tyre.contact_damping_factor = factor;
        const SolveResult r = solve(p, dt, true);
        ASSERT_TRUE(r.ok);
        const double m_eff = reduced_mass_kg(p.body.car_mass_kg / 4, wheel);
        EXPECT_LE(r.physics.suspension.damper_n_s_per_m * dt / m_eff, 1.0 + 1e-12);
        EXPECT_LE(r.physics.suspension.compressed_damper_n_s_per_m * dt / m_eff, 1.0 + 1e-12);
        EXPECT_LE(r.physics.tyre.contact_damper_n_s_per_m * dt / wheel, 1.0 + 1e-12);
        for (const auto& c : r.clamps) {
          EXPECT_EQ(c.binds, c.requested_n_s_per_m > c.limit_n_s_per_m) << c.parameter;
          EXPECT_DOUBLE_EQ(c.effective_n_s_per_m, std::min(c.requested_n_s_per_m, c.limit_n_s_per_m));
        }
      }
    }
  }
}

}  // namespace
}  // namespace tunesim
