// The tick pipeline with an injected clock: rate, pause / play / step, run modes, commands,
// events pre-processed while paused, acknowledgements naming the applying tick.
#include <gtest/gtest.h>

#include "sim_server/core/sim_loop.hpp"
#include "sim_server/core/world_step.hpp"
#include "sim_server/tuning/solver.hpp"

namespace tunesim {
namespace {

struct LoopFixture : ::testing::Test {
  Track track = Track::flat_ground();
  ManualClock clock;
  SimLoop loop{make_world(track, solve(default_designer_params()).physics), track, clock};

  // Advances wall time by dt_ns per update, n updates; returns ticks simulated.
  int run_updates(int n, int64_t dt_ns) {
    int ticks = 0;
    for (int i = 0; i < n; ++i) {
      clock.advance_ns(dt_ns);
      ticks += loop.update();
    }
    return ticks;
  }
};

TEST_F(LoopFixture, RealTimeRunsOneTickPerMillisecond) {
  run_updates(1, 0);
  const uint64_t start = loop.world().tick;
  run_updates(10000, 100000);  // 1 s of wall time in 0.1 ms updates
  EXPECT_NEAR(static_cast<double>(loop.world().tick - start), 1000.0, 1.0);
}

TEST_F(LoopFixture, SpeedFactorQuarterRunsAQuarterOfTheTicks) {
  loop.set_run_mode(RunMode::Factor, 0.25);
  run_updates(1, 0);
  const uint64_t start = loop.world().tick;
  run_updates(10000, 100000);
  EXPECT_NEAR(static_cast<double>(loop.world().tick - start), 250.0, 1.0);
}

TEST_F(LoopFixture, AsFastAsPossibleTicksEveryUpdate) {
  loop.set_run_mode(RunMode::AsFastAsPossible);
  EXPECT_EQ(run_updates(500, 0), 500);
}

TEST_F(LoopFixture, PauseStopsTicksAndStepAdvancesExactlyN) {
  loop.post([](SimLoop& l) { l.pause(); });
  run_updates(2, 1000000);
  const uint64_t paused_at = loop.world().tick;
  EXPECT_EQ(run_updates(100, 1000000), 0);
  EXPECT_EQ(loop.world().tick, paused_at);
  loop.post([](SimLoop& l) { l.step(37); });
  run_updates(200, 1000000);
  EXPECT_EQ(loop.world().tick, paused_at + 37);
  EXPECT_TRUE(loop.paused());
  loop.post([](SimLoop& l) { l.play(); });
  EXPECT_GT(run_updates(10, 1000000), 5);
}

TEST_F(LoopFixture, EventsArePreprocessedWhilePausedAndAppliedOnTheNextTick) {
  loop.post([](SimLoop& l) { l.pause(); });
  run_updates(1, 1000000);
  loop.post([](SimLoop& l) { l.live_inputs().events.push_back(InputEvent::ToggleAutoGearbox); });
  run_updates(5, 1000000);
  EXPECT_EQ(loop.live_inputs().events.size(), 1u) << "held while paused";
  EXPECT_TRUE(loop.world().car.drivetrain.auto_gearbox) << "not applied while paused";
  loop.post([](SimLoop& l) { l.step(1); });
  run_updates(3, 1000000);
  EXPECT_FALSE(loop.world().car.drivetrain.auto_gearbox);
  EXPECT_TRUE(loop.live_inputs().events.empty());
}

TEST_F(LoopFixture, AcknowledgementNamesTheTickThatAppliedTheInput) {
  loop.set_run_mode(RunMode::AsFastAsPossible);
  run_updates(10, 0);
  uint64_t acked = 0;
  loop.post([&](SimLoop& l) {
    l.live_inputs().values.throttle = 1.0;
    l.after_next_tick([&](uint64_t t) { acked = t; });
  });
  run_updates(1, 0);
  EXPECT_EQ(acked, loop.world().tick);
  EXPECT_EQ(loop.world().input.throttle, 1.0);
}

// A script holds the brake (and more), then resets: the reset tick and every tick after it run
// with neutral inputs, and the car is at rest at the start pose.
TEST_F(LoopFixture, ResetPutsHeldInputsToNeutral) {
  loop.set_run_mode(RunMode::AsFastAsPossible);
  loop.post([](SimLoop& l) {
    l.live_inputs().values = InputValues{0.7, 1.0, -0.4, 1.0};  // throttle, brake, steer, handbrake
  });
  run_updates(200, 0);
  ASSERT_EQ(loop.world().input.brake, 1.0);
  ASSERT_EQ(loop.world().input.handbrake, 1.0);
  loop.post([](SimLoop& l) { l.live_inputs().events.push_back(InputEvent::ResetCar); });
  run_updates(1, 0);
  EXPECT_EQ(loop.world().input, InputValues{}) << "the reset tick itself runs with neutral inputs";
  for (int i = 0; i < 50; ++i) {
    run_updates(1, 0);
    ASSERT_EQ(loop.world().input.brake, 0.0) << "tick " << loop.world().tick;
    ASSERT_EQ(loop.world().input.throttle, 0.0);
    ASSERT_EQ(loop.world().input.steer, 0.0);
    ASSERT_EQ(loop.world().input.handbrake, 0.0);
  }
  EXPECT_EQ(loop.live_inputs().values, InputValues{}) << "nothing held any more";
  // Nobody pressing anything on flat ground: 50 ms after the reset the car has not moved off.
  EXPECT_LT(loop.world().car.chassis.velocity_m_per_s.norm(), 0.05);
}

// Values set by a command after the reset (before the tick) stand: the order of commands counts.
TEST_F(LoopFixture, InputsSentAfterTheResetStand) {
  loop.post([](SimLoop& l) { l.pause(); });
  run_updates(1, 1000000);
  loop.post([](SimLoop& l) { l.live_inputs().values.throttle = 0.5; });
  loop.post([](SimLoop& l) { l.live_inputs().events.push_back(InputEvent::ResetCar); });
  loop.post([](SimLoop& l) { l.live_inputs().values.brake = 1.0; });
  loop.post([](SimLoop& l) { l.step(1); });
  run_updates(3, 1000000);
  EXPECT_EQ(loop.world().input.throttle, 0.0) << "held before the reset: cleared";
  EXPECT_EQ(loop.world().input.brake, 1.0) << "sent after the reset: applied";
}

TEST_F(LoopFixture, FallingFarBehindReanchorsInsteadOfBursting) {
  run_updates(1, 0);
  clock.advance_ns(2'000'000'000);  // the process was stopped for 2 s
  EXPECT_EQ(loop.update(), 1);
  EXPECT_EQ(loop.stats().deadline_resets, 1u);
  EXPECT_EQ(run_updates(10, 100000), 1) << "no catch-up burst after re-anchoring";
}

TEST(Input, ValidationNamesFieldValueAndRange) {
  InputValues v;
  v.steer = 1.5;
  const std::string msg = validate_input_values(v).message();
  EXPECT_NE(msg.find("steer"), std::string::npos);
  EXPECT_NE(msg.find("1.5"), std::string::npos);
  EXPECT_NE(msg.find("[-1, 1]"), std::string::npos);
  v.steer = 0;
  v.throttle = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(validate_input_values(v).error().field, "throttle");
  EXPECT_EQ(validate_input_values(v).error().value, "nan");
  EXPECT_EQ(validate_input_values(v).error().range, "[0, 1]");
  EXPECT_TRUE(validate_input_values(InputValues{}).ok());
  EXPECT_FALSE(validate_input_event(9).ok());
  EXPECT_EQ(validate_input_event(9).error().value, "9");
  EXPECT_TRUE(validate_input_event(2).ok());
  EXPECT_EQ(input_event_from_string("shift_up"), InputEvent::ShiftUp);
}

}  // namespace
}  // namespace tunesim
