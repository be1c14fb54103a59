// Damping ratio of each mode and the advice for binding limits, against figures worked by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "sim_server/tuning/limit_advice.hpp"
#include "sim_server/tuning/mode_damping.hpp"

namespace tunesim {
namespace {

bool mentions(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

const ModeDamping& mode(const std::vector<ModeDamping>& modes, const std::string& name) {
  for (const auto& m : modes)
    if (m.mode == name) return m;
  ADD_FAILURE() << "no mode " << name;
  return modes.front();
}

const LimitAdvice* advice_for(const std::vector<LimitAdvice>& list, const std::string& limit) {
  for (const auto& a : list)
    if (a.limit == limit) return &a;
  return nullptr;
}

// Default tuning, by hand (M = 1200 kg, m_w = 10 kg, g = 9.81):
//   rest length 0.4 / 0.8 = 0.5 m, k_s = 1200 * 9.81 / (4 * 0.2) = 14715 N/m
//   k_c = 10 * 5^2 / 0.05^2 = 100000 N/m,   k_t = 200000 N/m
//   c_s = 0.5 * 2 sqrt(14715 * 300) = 2101.0712 N s/m
//   c_c = 0.8 * 2 sqrt(100000 * 300) = 8763.5609 N s/m
//   c_t = 0.3 * 2 sqrt(200000 * 10) = 848.5281 N s/m
//   m_eff = 300 * 10 / 310 = 9.677419 kg, limit 9677.419 N s/m; c_s + c_c = 10864.632 > limit.
// Ratios c / (2 sqrt(k m)):
//   ride:               2101.0712 / (2 sqrt(14715 * 300))            = 0.5 (the factor)
//   wheel hop:          (2101.0712 + 848.5281) / (2 sqrt(214715 * 10)) = 2949.5993 / 2930.6314 = 1.006472
//   body on the stop:   10864.632 / (2 sqrt(114715 * 300)) = 10864.632 / 11732.765 = 0.926007;
//                       clamped 9677.419 / 11732.765 = 0.824819
//   wheel against stop: 10864.632 / (2 sqrt(114715 * 10)) = 10864.632 / 2142.1018 = 5.071950;
//                       clamped 9677.419 / 2142.1018 = 4.517722
//   compressed pair alone on the wheel: 8763.5609 / (2 sqrt(100000 * 10)) = 4.381780 = 0.8 sqrt(30)
TEST(ModeDamping, DefaultTuningByHand) {
  const DesignerParams d = default_designer_params();
  const SolveResult r = solve(d);
  ASSERT_TRUE(r.ok);
  const auto modes = mode_damping(d, r);
  EXPECT_NEAR(mode(modes, "ride").effective_ratio, 0.5, 1e-9);
  EXPECT_NEAR(mode(modes, "ride").mass_kg, 300, 1e-12);
  EXPECT_NEAR(mode(modes, "wheel_hop").effective_ratio, 1.006472, 1e-5);
  EXPECT_NEAR(mode(modes, "body_on_stop").requested_ratio, 0.926007, 1e-5);
  EXPECT_NEAR(mode(modes, "body_on_stop").effective_ratio, 0.824819, 1e-5);
  EXPECT_NEAR(mode(modes, "wheel_against_stop").requested_ratio, 5.071950, 1e-5);
  EXPECT_NEAR(mode(modes, "wheel_against_stop").effective_ratio, 4.517722, 1e-5);
  EXPECT_NEAR(mode(modes, "wheel_against_stop").mass_kg, 10, 1e-12);
  EXPECT_NEAR(compressed_pair_wheel_ratio(d, r), 0.8 * std::sqrt(30.0), 1e-9);
}

// The same travel and damping with 5 kg wheels, travel 0.05-0.25 m, sitting at 0.12 m:
//   rest 0.25 / 0.8 = 0.3125 m, k_s = 11772 / (4 * 0.1925) = 15288.312 N/m,
//   c_s = 0.5 * 2 sqrt(15288.312 * 300) = 2141.6100 N s/m; k_c = 5 * 25 / 0.0025 = 50000 N/m
//   m_eff = 300 * 5 / 305 = 4.9180328 kg, limit 4918.0328 N s/m
//   c_c requested 0.8 * 2 sqrt(50000 * 300) = 6196.7734 N s/m
//   outside the travel c_s + c_c stays at the limit for any factor above
//   f0 = (4918.0328 - 2141.6100) / (2 sqrt(50000 * 300)) = 2776.4228 / 7745.9667 = 0.358435
DesignerParams five_kg_wheels() {
  DesignerParams d = default_designer_params();
  d.body.wheel_mass_kg = 5;
  d.suspension.min_length_m = 0.05;
  d.suspension.max_length_m = 0.25;
  d.suspension.grounded_length_m = 0.12;
  return d;
}

TEST(LimitAdvice, OutsideTravelClampNamesTheFactorThresholdAndTheLapCount) {
  const DesignerParams d = five_kg_wheels();
  const SolveResult r = solve(d, kDefaultTickDtS, /*force=*/true);  // the body sits in the road
  ASSERT_TRUE(r.ok);
  LapLimitUse lap;
  lap.completed = true;
  lap.ticks = 40000;
  lap.damper_clamp_ticks = 375;
  lap.outside_travel_ticks = 375;
  lap.below_min_length_ticks = 300;
  lap.above_max_length_ticks = 75;
  const auto advice = advise_limits(d, r, body_clearance(d, kGravityMPerS2), &lap);
  const LimitAdvice* a = advice_for(advice, "suspension.outside_travel_damper_n_s_per_m");
  ASSERT_NE(a, nullptr);
  EXPECT_TRUE(mentions(a->summary, "8338.38")) << a->summary;  // 2141.6100 + 6196.7734
  EXPECT_TRUE(mentions(a->summary, "4918.03")) << a->summary;
  EXPECT_TRUE(mentions(a->summary, "59 %")) << a->summary;
  EXPECT_TRUE(mentions(a->how_often, "375 of 40000 ticks")) << a->how_often;
  ASSERT_FALSE(a->changes.empty());
  EXPECT_TRUE(mentions(a->changes[0], "lower suspension.compressed_damping_factor below 0.358435")) << a->changes[0];
  EXPECT_TRUE(mentions(a->note, "above 0.358435 leaves the physics identical")) << a->note;
  bool mass = false;
  for (const auto& c : a->changes) mass = mass || mentions(c, "raise body.wheel_mass_kg");
  EXPECT_TRUE(mass);
  // The body in the road and the scrape at full compression come with their own advice.
  EXPECT_NE(advice_for(advice, "body.ground_clearance_at_rest_m"), nullptr);
  EXPECT_NE(advice_for(advice, "body.ground_clearance_full_compression_m"), nullptr);
}

// Light wheels (2 kg), damping factor 1: the suspension damper itself binds. By hand:
//   m_eff = 300 * 2 / 302 = 1.9867550 kg, limit 1986.7550 N s/m;
//   c_s = 1 * 2 sqrt(14715 * 300) = 4202.1423 N s/m; the factor that fits is
//   1986.7550 / 4202.1423 = 0.472796; the ride damping ratio is 0.472796 instead of 1.
TEST(LimitAdvice, SuspensionDamperClampSaysTheRideCostAndTheFactorThatFits) {
  DesignerParams d = default_designer_params();
  d.body.wheel_mass_kg = 2;
  d.suspension.damping_factor = 1.0;
  const SolveResult r = solve(d);
  ASSERT_TRUE(r.ok);
  const auto advice = advise_limits(d, r, body_clearance(d, kGravityMPerS2), nullptr);
  const LimitAdvice* a = advice_for(advice, "suspension.damper_n_s_per_m");
  ASSERT_NE(a, nullptr);
  EXPECT_TRUE(mentions(a->cost, "0.473 instead of the requested 1")) << a->cost;
  EXPECT_TRUE(mentions(a->cost, "under-damped")) << a->cost;
  EXPECT_TRUE(mentions(a->changes[0], "lower suspension.damping_factor below 0.472796")) << a->changes[0];
  EXPECT_TRUE(mentions(a->note, "compressed_damping_factor has no effect")) << a->note;
  EXPECT_TRUE(mentions(a->how_often, "always")) << a->how_often;
}

TEST(LimitAdvice, NothingBindsNothingAdvised) {
  DesignerParams d = default_designer_params();
  d.suspension.compressed_damping_factor = 0.5;  // c_s + c_c = 2101 + 5477 < 9677
  d.suspension.min_length_m = 0.17;              // body clear of the road at full compression
  const SolveResult r = solve(d);
  ASSERT_TRUE(r.ok);
  EXPECT_TRUE(advise_limits(d, r, body_clearance(d, kGravityMPerS2), nullptr).empty());
}

}  // namespace
}  // namespace tunesim
