// Ground clearance of the body box and its refusal by solve(), against figures worked by hand.
#include <gtest/gtest.h>

#include "sim_server/tuning/clearance.hpp"
#include "sim_server/tuning/solver.hpp"

namespace tunesim {
namespace {

// The tuning a designer tried: 5 kg wheels, travel 0.05-0.25 m, sitting at 0.12 m, the rest at
// the defaults (1200 kg, tyre radius 0.35 m, tyre 200000 N/m, mount 0.15 m above the centre of
// mass, body box 0.7 m high).
DesignerParams low_car() {
  DesignerParams d = default_designer_params();
  d.body.wheel_mass_kg = 5;
  d.suspension.min_length_m = 0.05;
  d.suspension.max_length_m = 0.25;
  d.suspension.grounded_length_m = 0.12;
  return d;
}

bool mentions(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

TEST(Clearance, LowCarSitsInTheRoadByHand) {
  // Tyre deflection (300 + 5) kg * 9.81 / 200000 N/m = 0.01496025 m; centre of mass
  // 0.35 - 0.01496025 + 0.12 - 0.15 = 0.30503975 m; underside 0.30503975 - 0.35 = -0.04496025 m.
  // Full compression (0.05 m): underside -0.11496025 m. The body reaches the road at
  // L = 0.35 + 0.15 - (0.35 - 0.01496025) = 0.16496025 m.
  const BodyClearance c = body_clearance(low_car(), 9.81);
  EXPECT_NEAR(c.static_tyre_deflection_m, 0.01496025, 1e-12);
  EXPECT_NEAR(c.com_height_idle_m, 0.30503975, 1e-12);
  EXPECT_NEAR(c.underside_idle_m, -0.04496025, 1e-12);
  EXPECT_NEAR(c.underside_full_compression_m, -0.11496025, 1e-12);
  EXPECT_NEAR(c.touch_length_m, 0.16496025, 1e-12);
  EXPECT_TRUE(c.touches_at_rest);
  EXPECT_TRUE(c.scrapes_at_full_compression);
}

TEST(Clearance, DefaultClearsAtRestButScrapesAtFullCompression) {
  // Deflection 310 * 9.81 / 200000 = 0.0152055 m; idle underside 0.35 - 0.0152055 + 0.30 - 0.15
  // - 0.35 = 0.1347945 m; at min_length 0.15 m: -0.0152055 m (the body box reaches the road 15 mm
  // before the bump stop).
  const BodyClearance c = body_clearance(default_designer_params(), 9.81);
  EXPECT_NEAR(c.underside_idle_m, 0.1347945, 1e-12);
  EXPECT_NEAR(c.underside_full_compression_m, -0.0152055, 1e-12);
  EXPECT_FALSE(c.touches_at_rest);
  EXPECT_TRUE(c.scrapes_at_full_compression);
  EXPECT_TRUE(validate_clearance(default_designer_params(), 9.81).empty());
  const std::string fix = clearance_remedies(default_designer_params(), 0.0152055, "suspension.min_length_m");
  EXPECT_TRUE(mentions(fix, "raise suspension.min_length_m by more than 0.0152055 m (now 0.15)")) << fix;
  EXPECT_TRUE(mentions(fix, "lower body.body_height_m by more than 0.030411 m")) << fix;
}

TEST(Clearance, ErrorNamesTheParametersThatSetItAndTheDirection) {
  const auto errors = validate_clearance(low_car(), 9.81);
  ASSERT_EQ(errors.size(), 1u);
  const std::string& m = errors[0].message;
  EXPECT_EQ(errors[0].field, "body.ground_clearance_at_rest_m");
  EXPECT_TRUE(mentions(m, "0.04496")) << m;
  EXPECT_TRUE(mentions(m, "raise suspension.grounded_length_m")) << m;
  EXPECT_TRUE(mentions(m, "lower body.mount_height_above_com_m")) << m;
  EXPECT_TRUE(mentions(m, "lower body.body_height_m")) << m;
  EXPECT_TRUE(mentions(m, "raise tyre.radius_m")) << m;
}

TEST(Clearance, SolveRefusesABodyInTheRoadUnlessForced) {
  const SolveResult refused = solve(low_car());
  EXPECT_FALSE(refused.ok);
  EXPECT_TRUE(refused.stability.effective.stable) << "refused for the clearance alone";
  ASSERT_EQ(refused.errors.size(), 1u);
  EXPECT_EQ(refused.errors[0].field, "body.ground_clearance_at_rest_m");
  const SolveResult forced = solve(low_car(), kDefaultTickDtS, true);
  EXPECT_TRUE(forced.ok);
  EXPECT_TRUE(forced.forced);
  bool listed = false;
  for (const auto& l : forced.binding_limits) listed = listed || mentions(l, "sit in the road");
  EXPECT_TRUE(listed);
  // 4.5 cm more grounded length (0.165 m) lifts the body clear: accepted.
  DesignerParams fixed = low_car();
  fixed.suspension.grounded_length_m = 0.165;
  EXPECT_TRUE(solve(fixed).ok);
}

}  // namespace
}  // namespace tunesim
