// RK4 stability of the tyre treads (tread_stability.hpp), against eigenvalues worked by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "sim_server/tuning/solver.hpp"
#include "sim_server/tuning/tread_stability.hpp"

namespace tunesim {
namespace {

const TreadModeReport& mode(const SolveResult& r, const std::string& name) {
  for (const auto& t : r.stability.tread)
    if (t.name == name) return t;
  static const TreadModeReport none;
  ADD_FAILURE() << "no tread mode " << name;
  return none;
}

TEST(TreadStability, DefaultLongitudinalModeAtRestByHand) {
  // Default tuning: spin inertia 0.5 m_w r^2, so m = I / r^2 = 5 kg; k = 3 C_x / sigma =
  // 3 * 60000 / 0.35 = 514,286 N/m; c = C_x / v_low = 30,000 N s/m clamped to m / dt = 5,000.
  // lambda = -c/2m +- sqrt((c/2m)^2 - k/m) = -500 +- sqrt(250,000 - 102,857) = -500 +- 383.59:
  // -116.41 and -883.59 1/s, so lambda dt = -0.1164 and -0.8836, both inside (-2.785, 0).
  const SolveResult r = solve(default_designer_params());
  ASSERT_TRUE(r.ok);
  const TreadModeReport& t = mode(r, "tread_longitudinal");
  EXPECT_DOUBLE_EQ(t.mass_kg, 5.0);
  EXPECT_NEAR(t.stiffness_n_per_m, 514285.714, 0.01);
  EXPECT_DOUBLE_EQ(t.damper_n_s_per_m, 5000.0);
  ASSERT_EQ(t.modes.size(), 2u);
  EXPECT_NEAR(t.modes[0].z_re, -0.11641, 1e-5);
  EXPECT_NEAR(t.modes[1].z_re, -0.88359, 1e-5);
  EXPECT_TRUE(t.stable);
  EXPECT_TRUE(r.stability.tread_stable);
}

TEST(TreadStability, RollingAddsTheRelaxationRate) {
  // At 100 m/s the relaxation rate is a = v / sigma = 285.7 1/s: the trace becomes -(1000 + 285.7)
  // while det = k / m = 102,857 stays: lambda = -642.86 +- sqrt(413,265 - 102,857) = -642.86 +- 557.14,
  // i.e. -85.71 and -1200.0 1/s.
  const SolveResult r = solve(default_designer_params());
  const TreadModeReport& t = mode(r, "tread_longitudinal_rolling");
  ASSERT_EQ(t.modes.size(), 2u);
  EXPECT_NEAR(t.modes[0].eigenvalue_re_per_s, -85.714, 1e-3);
  EXPECT_NEAR(t.modes[1].eigenvalue_re_per_s, -1200.0, 1e-3);
}

TEST(TreadStability, StiffTreadOnALightWheelIsUnstableAndRefused) {
  // 1 kg wheels: m = 0.5 kg; C_x = 1e6 N: k = 3e6 / 0.35 = 8.571e6 N/m; c clamped to m / dt =
  // 500 N s/m. lambda = -500 +- i sqrt(1.7143e7 - 250,000) = -500 +- 4110.1 i: lambda dt =
  // -0.5 +- 4.11 i, far outside the RK4 region (|z| < 2.83 on the imaginary axis).
  DesignerParams d = default_designer_params();
  d.body.wheel_mass_kg = 1;
  d.tyre.longitudinal_stiffness_n = 1e6;
  const SolveResult r = solve(d);
  const TreadModeReport& t = mode(r, "tread_longitudinal");
  ASSERT_EQ(t.modes.size(), 1u);
  EXPECT_NEAR(t.modes[0].z_re, -0.5, 1e-9);
  EXPECT_NEAR(t.modes[0].z_im, 4.1101, 1e-4);
  EXPECT_FALSE(t.stable);
  EXPECT_FALSE(r.stability.tread_stable);
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.stability.effective.stable) << "only the tread is unstable";
  bool named = false;
  for (const auto& e : r.errors)
    named = named || (e.field == "stability.tread_longitudinal" &&
                      e.message.find("tyre.longitudinal_stiffness_n") != std::string::npos);
  EXPECT_TRUE(named) << "the refusal names the mode and the parameter to change";
  EXPECT_TRUE(solve(d, kDefaultTickDtS, true).ok) << "--force accepts it";
}

}  // namespace
}  // namespace tunesim
