// The lap manoeuvre drives the lap exactly as tunesim-demo does (sim_server/demo/lap_run.cpp):
// same path follower settings, same lap end, so the same lap time and airborne fractions.
#include "sim_server/demo/lap_run.hpp"
#include "study_test_support.hpp"

namespace tunesim {
namespace {

TEST(LapManoeuvre, EqualsTheDemoLap) {
  const ManoeuvreSetup s = testing::shipped("lap");
  const PhysicsParams p = testing::default_physics();
  const auto e = testing::evaluate(s, p);
  const LapSummary demo = drive_lap(s.track, p, 300);
  ASSERT_TRUE(demo.completed);
  EXPECT_EQ(e.metric("lap_time_s"), demo.lap_time_s);
  EXPECT_EQ(e.metric("airborne_front_left_fraction"), demo.airborne_fraction[0]);
  EXPECT_EQ(e.metric("airborne_rear_right_fraction"), demo.airborne_fraction[3]);
  EXPECT_EQ(e.metric("grip_losses_count"), static_cast<double>(demo.grip_losses));
  EXPECT_EQ(e.metric("clamp_hit_ticks"), static_cast<double>(demo.damper_clamp_ticks));
  double demo_max_compression = 0;
  for (double c : demo.max_compression) demo_max_compression = std::max(demo_max_compression, c);
  EXPECT_EQ(e.metric("max_compression_fraction"), demo_max_compression);
  EXPECT_EQ(e.metric("max_contact_iterations"), static_cast<double>(demo.max_newton_iterations));
}

}  // namespace
}  // namespace tunesim
