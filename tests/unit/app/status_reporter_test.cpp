// StatusReporter: one report describes one update (tick, counters, lateness totals, replay
// summary); a closed window gives the lateness percentiles of exactly its samples; the JSON
// keeps the schema's field order and turns reasons and replay into objects.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "sim_server/app/status_reporter.hpp"
#include "sim_server/config/track_file.hpp"
#include "sim_server/core/clock.hpp"
#include "sim_server/core/world_step.hpp"
#include "sim_server/tuning/solver.hpp"

namespace tunesim::app {
namespace {

struct LoopFixture {
  Track track = *load_track_file(std::string(TUNESIM_SOURCE_DIR) + "/data/tracks/gym.toml");
  ManualClock clock;
  SimLoop loop{make_world(track, solve(DesignerParams{}).physics), track, clock};
  LoopFixture() { loop.set_run_mode(RunMode::AsFastAsPossible); }
  void ticks(int n) {
    for (int i = 0; i < n; ++i) {
      clock.advance_ns(1000000);
      loop.update();
    }
  }
};

TEST(StatusReporter, OneReportIsOneUpdateAndTheWindowHasItsOwnPercentiles) {
  LoopFixture f;
  ServerStats stats;
  StatusReporter reporter(stats);
  StatusIdentity id;
  id.instance = "sim";
  id.auth_mode = "insecure";
  reporter.set_identity(id);
  f.ticks(7);
  // Lateness 1, 2, ..., 100 ms: nearest rank p50 = sample 50 (0-based) = 51 ms, p99 = 100 ms.
  for (int ms = 1; ms <= 100; ++ms) stats.add_lateness_ns(int64_t{ms} * 1000000);
  stats.drop("stale_input", 3);
  ++stats.inputs_applied;
  StatusExtras extras;
  extras.replay_mode = 1;
  extras.replay_json = R"({"current_tick": 7, "memory_bytes": 10})";
  const uint64_t n = reporter.windows_closed() + 1;
  reporter.take(f.loop, extras, true);
  const tunesim::status_t s = reporter.wait_window(n, 1000);
  EXPECT_EQ(s.tick, 7);
  EXPECT_EQ(s.tick_lateness_samples, 100);
  EXPECT_EQ(s.tick_lateness_over_0_5ms, 100);
  EXPECT_DOUBLE_EQ(s.tick_lateness_p50_ms, 51.0);
  EXPECT_DOUBLE_EQ(s.tick_lateness_p99_ms, 100.0);
  EXPECT_DOUBLE_EQ(s.tick_lateness_max_ms, 100.0);
  EXPECT_EQ(s.dropped_messages, 3);
  EXPECT_EQ(s.inputs_applied, 1);
  EXPECT_TRUE(s.recording);
  EXPECT_FALSE(s.replaying);

  // The next window holds only its own samples; totals keep counting.
  f.ticks(5);
  stats.add_lateness_ns(200000);  // 0.2 ms: not over 0.5 ms
  reporter.take(f.loop, extras, true);
  const tunesim::status_t s2 = reporter.wait_window(n + 1, 1000);
  EXPECT_EQ(s2.tick, 12);
  EXPECT_EQ(s2.tick_lateness_samples, 101);
  EXPECT_EQ(s2.tick_lateness_over_0_5ms, 100);
  EXPECT_DOUBLE_EQ(s2.tick_lateness_max_ms, 0.2);

  // A report between windows is fresh in tick and totals, and keeps the last window's figures.
  f.ticks(1);
  reporter.take(f.loop, extras, false);
  const tunesim::status_t s3 = reporter.latest();
  EXPECT_EQ(s3.tick, 13);
  EXPECT_DOUBLE_EQ(s3.tick_lateness_max_ms, 0.2);

  const nlohmann::ordered_json j = nlohmann::ordered_json::parse(status_json(s3));
  std::vector<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
  ASSERT_GE(keys.size(), 6u);
  EXPECT_EQ(keys.front(), "instance");
  EXPECT_EQ(keys.back(), "auth_mode");
  EXPECT_EQ(j["dropped_by_reason"]["stale_input"], 3);
  EXPECT_EQ(j["replay"]["current_tick"], 7);
  EXPECT_EQ(j["tick"], 13);
  EXPECT_FALSE(j.contains("replay_json"));
  EXPECT_FALSE(j.contains("reason_counts"));
}

TEST(StatusReporter, WaitingForAWindowTheSimThreadNeverTakesReturnsWithinTheTimeout) {
  ServerStats stats;
  StatusReporter reporter(stats);
  StatusIdentity id;
  id.instance = "sim";
  reporter.set_identity(id);
  const auto t0 = std::chrono::steady_clock::now();
  const tunesim::status_t s = reporter.wait_window(1, 50);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(1000));
  EXPECT_EQ(s.instance, "sim");  // the identity, before any report
}

}  // namespace
}  // namespace tunesim::app
