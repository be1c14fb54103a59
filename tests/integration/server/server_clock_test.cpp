// Through the real daemon: inputs drive the car; pause stops ticks while input events are
// still pre-processed; step N advances exactly N ticks; repeated request ids are not re-applied.
#include <nlohmann/json.hpp>

#include "server_fixture.hpp"

namespace tunesim::testing {
namespace {

using R = tunesim::request_t;

TEST_P(ServerTest, InputsChangeTheCarState) {
  Start(0);
  auto before = c().wait_for<tunesim::state_t>(c().states_, [](const tunesim::state_t&) { return true; }, 3000ms);
  ASSERT_TRUE(before);
  auto in = c().make_input();
  in.value_mask = tunesim::input_t::THROTTLE | tunesim::input_t::STEER;
  in.throttle = 1.0;
  in.steer = 0.0;
  c().send_input(in);
  auto ack = c().wait_ack(in.seq);
  ASSERT_TRUE(ack);
  EXPECT_TRUE(ack->ok) << ack->error;
  EXPECT_GT(ack->applied_tick, before->tick);
  // 1.5 s of full throttle in real time.
  auto moving = c().wait_for<tunesim::state_t>(
      c().states_, [&](const tunesim::state_t& s) { return s.tick >= ack->applied_tick + 1500; }, 5000ms);
  ASSERT_TRUE(moving);
  EXPECT_DOUBLE_EQ(moving->throttle, 1.0);
  EXPECT_GT(moving->forward_speed_m_per_s, 2.0);
  const double dx = moving->position_m[0] - before->position_m[0];
  const double dy = moving->position_m[1] - before->position_m[1];
  EXPECT_GT(std::hypot(dx, dy), 1.0);
  // The state applied at the acked tick carries the new throttle, the one before it does not.
  auto at = StateAt(ack->applied_tick, 100ms);
  if (at) {
    EXPECT_DOUBLE_EQ(at->throttle, 1.0);
  }
}

TEST_P(ServerTest, PauseStopsTicksButInputEventsArePreprocessed) {
  Start(1);
  auto paused = Simple(R::PAUSE);
  ASSERT_TRUE(paused.ok) << paused.error;
  const int64_t t = paused.tick;
  auto st = c().wait_for<tunesim::state_t>(c().states_, [&](const tunesim::state_t& s) { return s.paused; }, 3000ms);
  ASSERT_TRUE(st);
  EXPECT_EQ(st->tick, t);
  ASSERT_TRUE(st->auto_gearbox);

  auto in = c().make_input();
  in.value_mask = tunesim::input_t::THROTTLE;
  in.throttle = 0.5;
  in.events = {tunesim::input_t::EVENT_TOGGLE_AUTO_GEARBOX};
  in.event_count = 1;
  c().send_input(in);
  auto ack = c().wait_ack(in.seq);
  ASSERT_TRUE(ack);
  EXPECT_TRUE(ack->ok) << ack->error;
  EXPECT_EQ(ack->applied_tick, t + 1);  // pre-processed now, applied by the next tick

  // A STATE published after the ack (the paused server's repeat) still shows tick t.
  auto repeated = NextState();
  ASSERT_TRUE(repeated) << "no STATE from the paused server";
  EXPECT_EQ(repeated->tick, t) << "a tick ran while paused";
  for (const auto& s : c().snapshot(c().states_)) EXPECT_LE(s.tick, t) << "a tick ran while paused";
  auto status = Simple(R::GET_STATUS);
  EXPECT_EQ(status.tick, t);

  auto stepped = Step(1);
  ASSERT_TRUE(stepped.ok) << stepped.error;
  EXPECT_EQ(stepped.tick, t + 1);
  auto after = StateAt(t + 1);
  ASSERT_TRUE(after);
  EXPECT_FALSE(after->auto_gearbox);  // the event queued while paused was applied on tick t+1
  EXPECT_DOUBLE_EQ(after->throttle, 0.5);
  EXPECT_TRUE(after->paused);
}

TEST_P(ServerTest, StepAdvancesExactlyNTicks) {
  Start(2);
  auto paused = Simple(R::PAUSE);
  ASSERT_TRUE(paused.ok);
  const int64_t t = paused.tick;
  auto stepped = Step(37);
  ASSERT_TRUE(stepped.ok) << stepped.error;
  EXPECT_EQ(stepped.tick, t + 37);
  auto j = nlohmann::json::parse(stepped.payload_json);
  EXPECT_EQ(j["count"].get<int64_t>(), 37);
  // A STATE published at or after the last stepped tick shows that tick: no tick ran on since.
  // (Over DDS a STATE of an earlier tick may still arrive after the reply: another topic.)
  const size_t seen = c().count(c().states_);
  auto repeated = c().wait_for<tunesim::state_t>(
      c().states_, [&](const tunesim::state_t& s) { return s.tick >= t + 37; }, 3000ms, seen);
  ASSERT_TRUE(repeated);
  EXPECT_EQ(repeated->tick, t + 37);
  EXPECT_EQ(Simple(R::GET_STATUS).tick, t + 37);
  auto last = StateAt(t + 37);
  ASSERT_TRUE(last);
  EXPECT_TRUE(last->paused);
  auto again = Step(1000);
  EXPECT_EQ(again.tick, t + 1037);
  // Play resumes ticking.
  ASSERT_TRUE(Simple(R::PLAY).ok);
  auto later = c().wait_for<tunesim::state_t>(
      c().states_, [&](const tunesim::state_t& s) { return !s.paused && s.tick > t + 1200; }, 3000ms);
  EXPECT_TRUE(later);
}

TEST_P(ServerTest, RepeatedRequestIdsAreNotReapplied) {
  Start(3);
  ASSERT_TRUE(Simple(R::PAUSE).ok);
  auto step = c().make_request(R::STEP);
  step.count = 10;
  auto first = Request(step);
  ASSERT_TRUE(first.ok);
  // Same (client_id, request_id) again, three times: the cached reply, no more ticks.
  for (int i = 0; i < 3; ++i) {
    auto repeat = Request(step);
    EXPECT_TRUE(repeat.ok);
    EXPECT_EQ(repeat.tick, first.tick);
    EXPECT_EQ(repeat.payload_json, first.payload_json);
  }
  auto repeated = NextState();  // published after the repeats were answered
  ASSERT_TRUE(repeated);
  EXPECT_EQ(repeated->tick, first.tick);
  EXPECT_EQ(Simple(R::GET_STATUS).tick, first.tick);
  // A new id does step.
  step.request_id = 999;
  EXPECT_EQ(Request(step).tick, first.tick + 10);
  auto status = c().status();
  ASSERT_TRUE(status);
  EXPECT_GE(status->requests_repeated, 3);
}

TEST_P(ServerTest, RunModeAndResetCar) {
  Start(4);
  auto r = c().make_request(R::SET_RUN_MODE);
  r.mode = R::MODE_MAX;
  auto rep = Request(r);
  ASSERT_TRUE(rep.ok) << rep.error;
  EXPECT_EQ(nlohmann::json::parse(rep.payload_json)["mode"], "max");
  // As fast as possible: well over 1 kHz of sim time per wall second.
  auto s0 = Simple(R::GET_STATUS);
  std::this_thread::sleep_for(500ms);
  auto s1 = Simple(R::GET_STATUS);
  EXPECT_GT(s1.tick - s0.tick, 1000);
  r = c().make_request(R::SET_RUN_MODE);
  r.mode = R::MODE_FACTOR;
  r.factor = 0.25;
  rep = Request(r);
  ASSERT_TRUE(rep.ok) << rep.error;
  auto in = c().make_input();
  in.value_mask = tunesim::input_t::THROTTLE;
  in.throttle = 1;
  c().send_input(in);
  ASSERT_TRUE(c().wait_ack(in.seq));
  // Wait (at a quarter of real time) until the throttle has moved the car, not a fixed time.
  EXPECT_TRUE(c().wait_for<tunesim::state_t>(
      c().states_, [](const tunesim::state_t& s) { return s.speed_m_per_s > 0.5; }, 10000ms))
      << "the car did not pass 0.5 m/s under full throttle";
  ASSERT_TRUE(Simple(R::PAUSE).ok);
  auto moved = LatestState();
  ASSERT_TRUE(moved);
  EXPECT_GT(moved->speed_m_per_s, 0.5);
  auto reset = Simple(R::RESET_CAR);
  ASSERT_TRUE(reset.ok) << reset.error;
  ASSERT_TRUE(Step(1).ok);
  auto after = StateAt(reset.tick);
  ASSERT_TRUE(after);
  EXPECT_LT(after->speed_m_per_s, 0.1);
}

INSTANTIATE_TEST_SUITE_P(Transports, ServerTest, ::testing::Values("lcm", "dds"), TransportName);

}  // namespace
}  // namespace tunesim::testing
