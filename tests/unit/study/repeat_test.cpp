// Bit-identical repeats: two runs of the same manoeuvre and tuning give the same bytes of every
// metric (all of metric_names.hpp, not only the listed ones) and the same trace.
#include <cstring>

#include "sim_server/study/metric_names.hpp"
#include "sim_server/study/report.hpp"
#include "study_test_support.hpp"

namespace tunesim {
namespace {

std::string all_metrics_json(const ManoeuvreSetup& s, const Trace& t, const PhysicsParams& p) {
  MetricValues all;
  for (const MetricInfo& m : kMetricInfos) all.emplace_back(std::string(m.name), compute_metric(std::string(m.name), s.manoeuvre, t, p));
  return metrics_json(s.manoeuvre.name, all);
}

bool same_sample(const TraceSample& a, const TraceSample& b) {
  auto bits = [](double x) { uint64_t u; std::memcpy(&u, &x, 8); return u; };
  bool same = bits(a.t_s) == bits(b.t_s) && bits(a.speed_m_per_s) == bits(b.speed_m_per_s) &&
              bits(a.height_m) == bits(b.height_m) && bits(a.yaw_rate_rad_per_s) == bits(b.yaw_rate_rad_per_s) &&
              bits(a.pitch_rad) == bits(b.pitch_rad) && bits(a.roll_rad) == bits(b.roll_rad) &&
              a.max_newton_iterations == b.max_newton_iterations && a.grip_losses == b.grip_losses;
  for (int i = 0; i < kWheelCount; ++i)
    same = same && bits(a.suspension_length_m[i]) == bits(b.suspension_length_m[i]) &&
           bits(a.normal_force_n[i]) == bits(b.normal_force_n[i]) && a.in_contact[i] == b.in_contact[i] &&
           a.sliding[i] == b.sliding[i];
  return same;
}

class Repeat : public ::testing::TestWithParam<std::string> {};

TEST_P(Repeat, TwoRunsGiveTheSameBytes) {
  const ManoeuvreSetup s = testing::shipped(GetParam());
  const PhysicsParams p = testing::default_physics();
  const auto a = testing::evaluate(s, p);
  const auto b = testing::evaluate(s, p);
  EXPECT_EQ(all_metrics_json(s, a.trace, p), all_metrics_json(s, b.trace, p));
  ASSERT_EQ(a.trace.samples.size(), b.trace.samples.size());
  for (size_t i = 0; i < a.trace.samples.size(); ++i)
    ASSERT_TRUE(same_sample(a.trace.samples[i], b.trace.samples[i])) << "first difference at sample " << i;
}

INSTANTIATE_TEST_SUITE_P(Shipped, Repeat,
                         ::testing::Values("settle", "bump", "banked_hairpin", "launch", "braking", "step_steer", "lap"));

// A different tuning changes the metrics (the repeat test above is not comparing constants).
TEST(RepeatControl, ADifferentTuningChangesTheMetrics) {
  const ManoeuvreSetup s = testing::shipped("settle");
  DesignerParams d = default_designer_params();
  d.suspension.damping_factor = 0.3;
  const PhysicsParams soft = solve(d).physics;
  const PhysicsParams p = testing::default_physics();
  EXPECT_NE(testing::evaluate(s, p).metric("overshoot_fraction"), testing::evaluate(s, soft).metric("overshoot_fraction"));
}

}  // namespace
}  // namespace tunesim
