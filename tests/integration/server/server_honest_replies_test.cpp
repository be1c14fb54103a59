// Replies that say what happened: a revert says whether the server plays on; a paused server
// repeats its STATE so a late watcher sees where it is; an INPUT or retune during a replay is
// answered "not applied" with the hint to take over; GET_STATUS describes one tick; the
// history stays within its memory budget in max mode and the kept range still replays.
#include <nlohmann/json.hpp>

#include "server_fixture.hpp"

namespace tunesim::testing {
namespace {

using R = tunesim::request_t;
using nlohmann::json;

class HonestRepliesTest : public ServerTest {};

TEST_P(HonestRepliesTest, RevertPausedStateAndRefusalsWhileReplaying) {
  Start(27, {"--paused"});  // LCM port 7727, DDS domain 37 (frames tests use 7900 + index)
  ASSERT_TRUE(Step(300).ok);

  // Revert while paused: stays paused, says so, and the STATE at tick 100 comes once at once
  // and again within the 1 s repeat of a paused server.
  auto revert = c().make_request(R::REVERT);
  revert.tick = 100;
  const size_t before = c().count(c().states_);
  const auto rev = Request(revert);
  ASSERT_TRUE(rev.ok) << rev.error;
  const json p = json::parse(rev.payload_json);
  EXPECT_EQ(p["paused"], true);
  EXPECT_NE(p["next"].get<std::string>().find("paused at tick 100"), std::string::npos) << p.dump();
  auto at100 = [](const tunesim::state_t& s) { return s.tick == 100; };
  ASSERT_TRUE(c().wait_for<tunesim::state_t>(c().states_, at100, 2000ms, before));
  const size_t after_first = c().count(c().states_);
  const auto repeated = c().wait_for<tunesim::state_t>(c().states_, at100, 2500ms, after_first);
  ASSERT_TRUE(repeated) << "a paused server repeats its STATE at least once a second";
  EXPECT_TRUE(repeated->paused);
  EXPECT_EQ(repeated->replay_mode, 2);

  // Replaying: an INPUT is not applied, and the ack says why and what to do.
  auto in = c().make_input();
  in.value_mask = tunesim::input_t::THROTTLE;
  in.throttle = 1.0;
  c().send_input(in);
  const auto ack = c().wait_ack(in.seq);
  ASSERT_TRUE(ack);
  EXPECT_FALSE(ack->ok);
  EXPECT_NE(ack->error.find("replaying"), std::string::npos) << ack->error;
  EXPECT_NE(ack->error.find("tunesim takeover"), std::string::npos) << ack->error;

  // A retune: refused the same way, with applied: false, and the tuning revision unchanged.
  const auto tuning_before = json::parse(Simple(R::GET_TUNING).payload_json);
  auto tune = c().make_request(R::SET_TUNING_VALUES);
  tune.text = "suspension.damping_factor=0.7";
  const auto tuned = Request(tune);
  EXPECT_FALSE(tuned.ok);
  EXPECT_NE(tuned.error.find("tunesim takeover"), std::string::npos) << tuned.error;
  EXPECT_EQ(json::parse(tuned.payload_json)["applied"], false);
  const auto tuning_after = json::parse(Simple(R::GET_TUNING).payload_json);
  EXPECT_EQ(tuning_after["revision"], tuning_before["revision"]);

  // Both are counted by reason; GET_STATUS is taken at one tick (replay summary included).
  const json st = json::parse(Simple(R::GET_STATUS).payload_json);
  EXPECT_EQ(st["dropped_by_reason"]["replaying.INPUT"], 1);
  EXPECT_EQ(st["dropped_by_reason"]["replaying.SET_TUNING_VALUES"], 1);
  EXPECT_EQ(st["tick"], 100);
  EXPECT_EQ(st["replay"]["current_tick"], st["tick"]);

  // After a takeover the same input is applied.
  ASSERT_TRUE(Simple(R::TAKEOVER).ok);
  auto live = c().make_input();
  live.value_mask = tunesim::input_t::THROTTLE;
  live.throttle = 1.0;
  c().send_input(live);
  const auto live_ack = c().wait_ack(live.seq);
  ASSERT_TRUE(live_ack);
  EXPECT_TRUE(live_ack->ok) << live_ack->error;

  // Revert while playing: plays on from the reverted tick, and says so.
  ASSERT_TRUE(Step(100).ok);
  ASSERT_TRUE(Simple(R::PLAY).ok);
  revert = c().make_request(R::REVERT);
  revert.tick = 50;
  const auto playing = Request(revert);
  ASSERT_TRUE(playing.ok) << playing.error;
  const json q = json::parse(playing.payload_json);
  EXPECT_EQ(q["paused"], false);
  EXPECT_NE(q["next"].get<std::string>().find("playing on from tick 50"), std::string::npos) << q.dump();
}

TEST_P(HonestRepliesTest, MaxModeHistoryStaysWithinItsBudgetAndTheKeptRangeReplays) {
  // STATE once per 1000 ticks: in max mode a higher rate would flood the test client.
  Start(28, {"--mode", "max", "--history-budget-mb", "8", "--state-rate-hz", "1"});
  // ~250k recorded ticks fill 8 MiB; poll until the oldest ticks were dropped.
  json st;
  const auto deadline = std::chrono::steady_clock::now() + 90s;
  for (;;) {
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << "no ticks dropped: " << st.dump();
    auto rep = c().simple(R::GET_STATUS);
    ASSERT_TRUE(rep);
    if (!rep->ok) continue;  // "server busy" on a loaded machine: ask again
    st = json::parse(rep->payload_json);
    // All of one report is taken at one tick, even while ticking as fast as possible.
    ASSERT_EQ(st["replay"]["current_tick"], st["tick"]);
    ASSERT_LE(st["replay"]["memory_bytes"].get<int64_t>(), 8 << 20) << st["replay"].dump();
    if (st["replay"]["ticks_dropped"].get<int64_t>() > 0) break;
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << "no ticks dropped: " << st["replay"].dump();
    std::this_thread::sleep_for(200ms);
  }
  EXPECT_EQ(st["replay"]["budget_bytes"], 8 << 20);
  ASSERT_TRUE(Simple(R::PAUSE).ok);
  const json h = json::parse(Simple(R::HISTORY).payload_json);
  const int64_t first = h["first_tick"].get<int64_t>();
  EXPECT_GT(first, 0);
  EXPECT_LE(h["memory_bytes"].get<int64_t>(), 8 << 20);

  // The oldest kept ticks replay with every CRC matching: the replay pauses at its end, no DESYNC.
  auto replay = c().make_request(R::REPLAY);
  replay.from_tick = first;
  replay.to_tick = first + 3000;
  const size_t from = c().count(c().states_);
  const auto rep = Request(replay);
  ASSERT_TRUE(rep.ok) << rep.error;
  const int64_t end_tick = first + 3000;
  ASSERT_TRUE(c().wait_for<tunesim::state_t>(
      c().states_, [&](const auto& s) { return s.tick == end_tick && s.paused; }, 20000ms, from));
  for (const auto& ev : c().snapshot(c().events_))
    for (const auto& e : ev.events) EXPECT_NE(e.name, "DESYNC") << e.text;
  const json after = json::parse(Simple(R::HISTORY).payload_json);
  EXPECT_GE(after["snapshots_compared"].get<int64_t>(), 30);
}

INSTANTIATE_TEST_SUITE_P(Transports, HonestRepliesTest, ::testing::Values("lcm", "dds"), TransportName);

}  // namespace
}  // namespace tunesim::testing
