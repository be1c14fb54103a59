// The history's one memory budget: a long max-mode recording stays within it (the oldest ticks
// are dropped a keyframe at a time), and the kept range still replays with every CRC matching.
#include "replay_test_support.hpp"
#include "sim_server/replay/history.hpp"
#include "sim_server/replay/replay_engine.hpp"
#include "sim_server/replay/replay_file.hpp"

namespace tunesim::test {
namespace {

TEST(HistoryBudget, LongRecordingStaysWithinTheBudgetAndTheKeptRangeReplays) {
  ReplayConfig cfg = default_config();
  cfg.history_budget_bytes = 8u << 20;   // the smallest allowed: fills after ~250k ticks
  cfg.keyframe_budget_bytes = 2u << 20;  // a quarter, as the daemon sets it
  Session s(cfg);
  ASSERT_TRUE(s.replay.set_recording(true).ok());
  constexpr uint64_t kTicks = 500000;  // 8 simulated minutes
  uint64_t most_bytes = 0;
  for (uint64_t done = 0; done < kTicks; done += 1000) {
    s.drive(1000);
    const HistoryInfo info = s.replay.history_info();
    most_bytes = std::max(most_bytes, info.memory_bytes);
    ASSERT_LE(info.memory_bytes, cfg.history_budget_bytes)
        << "ticks [" << info.first_tick << ", " << info.last_tick << "], " << info.keyframe_count << " keyframes";
  }
  const HistoryInfo info = s.replay.history_info();
  EXPECT_EQ(info.last_tick, kTicks);
  EXPECT_EQ(info.budget_bytes, cfg.history_budget_bytes);
  // Without the budget all 300k ticks would be kept; with it the oldest went.
  EXPECT_GT(info.first_tick, 0u);
  EXPECT_EQ(info.ticks_dropped, info.first_tick);
  EXPECT_GT(most_bytes, cfg.history_budget_bytes / 2);  // the budget was really reached
  // Reverting before the kept range is an error that names the range.
  const auto before = s.replay.revert(info.first_tick - 1);
  ASSERT_FALSE(before.ok());
  EXPECT_NE(before.error().message.find("outside history [" + std::to_string(info.first_tick)), std::string::npos)
      << before.error().message;

  // Several 1 MiB hash segments of ticks are kept (each 1 MiB / (4 + 2 * components) ticks).
  EXPECT_GT(kTicks - info.first_tick, 100000u);
  // The oldest kept stretch and the newest replay with every CRC matching (one per 100 ticks).
  for (uint64_t from : {info.first_tick, kTicks - 10000}) {
    ASSERT_TRUE(s.replay.replay(from, from + 10000).ok()) << from;
    s.loop.play();  // the previous replay paused at its end
    const uint64_t ran = s.run_ticks(10000);
    EXPECT_EQ(ran, 10000u) << "from " << from << ", stopped at " << s.loop.world().tick;
    ASSERT_FALSE(s.replay.last_desync().has_value()) << s.replay.last_desync()->summary();
    EXPECT_GE(s.replay.history_info().snapshots_compared, 100u);
  }

  // The saved file holds the kept range, starting at its first tick, and verifies offline there.
  std::vector<uint8_t> bytes;
  ASSERT_TRUE(s.replay.serialize(bytes).ok());
  auto lr = parse_recording(bytes, "kept.tsr", Env::get().registry);
  ASSERT_TRUE(lr.ok()) << lr.error().message;
  const Recording& rec = lr->recording;
  EXPECT_EQ(rec.history.first_tick(), info.first_tick);
  EXPECT_EQ(rec.history.last_tick(), kTicks);
  VerifyOptions opt;
  opt.to_tick = info.first_tick + 5000;
  const auto verified = verify_recording(Env::get().registry, Env::get().track, rec, opt);
  ASSERT_TRUE(verified.ok()) << verified.error().message;
  const VerifyResult& r = *verified;
  EXPECT_TRUE(r.matched()) << r.desync->summary();
  // One CRC record per 100 ticks in (first, first + 5000], and one at first when the history
  // starts on a snapshot tick (it may start on a hash segment's keyframe instead).
  EXPECT_EQ(r.snapshots_compared, info.first_tick % 100 == 0 ? 51u : 50u);
}

TEST(HistoryBudget, DropBeforeKeepsTheRestReadable) {
  // A history of 2000 ticks whose throttle is the tick number / 10000: after dropping the
  // first 1234 ticks, the records and hashes of the rest read back unchanged.
  History h;
  TickHash hash;
  hash.whole = 7;
  hash.components = {1, 2, 3};
  h.reset(0, InputValues{}, hash);
  for (uint64_t t = 1; t <= 2000; ++t) {
    TickInputs in;
    in.values.throttle = static_cast<double>(t) / 10000.0;
    hash.whole = static_cast<uint32_t>(t);
    h.append(in, hash);
  }
  h.drop_before(1234);
  EXPECT_EQ(h.first_tick(), 1234u);
  EXPECT_EQ(h.last_tick(), 2000u);
  EXPECT_EQ(h.whole_hash_at(1234), 1234u);
  EXPECT_EQ(h.whole_hash_at(2000), 2000u);
  EXPECT_EQ(h.values_at(1234).throttle, 0.1234);
  History::Cursor c = h.cursor_at(1235);
  TickInputs in;
  for (uint64_t t = 1235; t <= 2000; ++t) {
    h.read(c, in);
    ASSERT_EQ(in.values.throttle, static_cast<double>(t) / 10000.0) << t;
  }
  // Appending and cutting still work after the drop.
  h.cut_after(1500);
  EXPECT_EQ(h.last_tick(), 1500u);
  TickInputs more;
  more.values.throttle = 0.5;
  hash.whole = 99;
  h.append(more, hash);
  EXPECT_EQ(h.whole_hash_at(1501), 99u);
  EXPECT_EQ(h.values_at(1501).throttle, 0.5);
}

}  // namespace
}  // namespace tunesim::test
