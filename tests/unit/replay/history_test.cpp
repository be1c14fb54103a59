// History records, random access, cuts, and the keyframe budget with thinning.
#include "replay_test_support.hpp"
#include "sim_server/replay/history.hpp"

namespace tunesim::test {
namespace {

TickInputs inputs_for(uint64_t tick) {
  TickInputs in;
  in.values.throttle = (tick / 3) % 7 * 0.125;  // changes every 3 ticks
  in.values.steer = tick % 50 < 25 ? -0.5 : 0.25;
  if (tick % 97 == 0) in.events = {InputEvent::ShiftUp, InputEvent::ShiftDown};
  if (tick % 1001 == 0) {
    in.tuning = Env::get().params;
    in.tuning->gravity_m_per_s2 = 9.0 + tick * 1e-6;
  }
  return in;
}
TickHash hash_for(uint64_t tick, size_t n) {
  TickHash h;
  h.whole = uint32_t(tick * 2654435761u);
  for (size_t i = 0; i < n; ++i) h.components.push_back(uint16_t(tick + i));
  return h;
}

TEST(History, RandomAccessReadsBackEveryRecord) {
  History h;
  const uint64_t first = 500;
  h.reset(first, InputValues{}, hash_for(first, 8));
  for (uint64_t t = first + 1; t <= first + 5000; ++t) h.append(inputs_for(t), hash_for(t, 8));
  EXPECT_EQ(h.last_tick(), first + 5000);
  for (uint64_t start : {first + 1, first + 2, first + 256, first + 257, first + 3003, first + 5000}) {
    History::Cursor c = h.cursor_at(start);
    TickInputs in;
    for (uint64_t t = start; t <= std::min(start + 600, h.last_tick()); ++t) {
      h.read(c, in);
      const TickInputs want = inputs_for(t);
      ASSERT_EQ(in.values, want.values) << t;
      ASSERT_EQ(in.events, want.events) << t;
      ASSERT_EQ(in.tuning.has_value(), want.tuning.has_value()) << t;
      if (want.tuning) {
        ASSERT_EQ(in.tuning->gravity_m_per_s2, want.tuning->gravity_m_per_s2) << t;
      }
      ASSERT_EQ(h.hash_at(t), hash_for(t, 8)) << t;
    }
  }
  EXPECT_EQ(h.values_at(first), InputValues{});
  EXPECT_EQ(h.values_at(first + 77), inputs_for(first + 77).values);
}

TEST(History, CutAfterDropsTheFutureAndAppendsContinue) {
  History h;
  h.reset(0, InputValues{}, hash_for(0, 3));
  for (uint64_t t = 1; t <= 3000; ++t) {
    h.append(inputs_for(t), hash_for(t, 3));
    if (t % 100 == 0) h.add_snapshot_crc(SnapshotCrc{t, uint32_t(t), {1, 2, 3}});
  }
  h.cut_after(1234);
  EXPECT_EQ(h.last_tick(), 1234u);
  EXPECT_EQ(h.snapshot_crcs().back().tick, 1200u);
  EXPECT_EQ(h.values_at(1234), inputs_for(1234).values);
  TickInputs other;
  other.values.brake = 1;
  h.append(other, hash_for(99999, 3));
  TickInputs back;
  History::Cursor c = h.cursor_at(1235);
  h.read(c, back);
  EXPECT_EQ(back.values.brake, 1.0);
  EXPECT_EQ(back.values.throttle, 0.0);  // the new record, not the cut one
  EXPECT_EQ(h.hash_at(1235), hash_for(99999, 3));
}

// Records from a file are checked before they are kept. Record layout (tick_codec.hpp): byte 0
// flags (0x40 = events follow, no value changed), byte 1 the event count, then the codes, which
// are 1..4 (reset_car, shift_up, shift_down, toggle_auto_gearbox).
TEST(History, AppendEncodedRejectsBadRecordsNamingByteFieldAndRange) {
  History h;
  h.reset(0, InputValues{}, hash_for(0, 3));
  const uint8_t bad_code[] = {0x40, 1, 9};
  const Result<void> code = h.append_encoded(bad_code, sizeof bad_code, hash_for(1, 3));
  ASSERT_FALSE(code.ok());
  EXPECT_EQ(code.error().message, "tick record byte 2: event code 9 outside [1, 4]");
  EXPECT_EQ(code.error().field, "tick.record.event");
  EXPECT_EQ(code.error().value, "9");
  EXPECT_EQ(code.error().range, "[1, 4]");
  // Three events announced, one byte left after the count at byte 2.
  const uint8_t short_events[] = {0x40, 3, 1};
  const Result<void> cut = h.append_encoded(short_events, sizeof short_events, hash_for(1, 3));
  ASSERT_FALSE(cut.ok());
  EXPECT_EQ(cut.error().message, "tick record byte 2: events needs 3 bytes, 1 left");
  EXPECT_EQ(cut.error().field, "tick.record.events");
  const uint8_t good[] = {0x40, 1, 2};
  const Result<void> wrong_hash = h.append_encoded(good, sizeof good, hash_for(1, 2));
  ASSERT_FALSE(wrong_hash.ok());
  EXPECT_EQ(wrong_hash.error().message, "tick hash has the wrong component count");
  EXPECT_EQ(wrong_hash.error().value, "2");
  EXPECT_EQ(wrong_hash.error().range, "3");
  EXPECT_EQ(h.last_tick(), 0u) << "a rejected record is not kept";
  ASSERT_TRUE(h.append_encoded(good, sizeof good, hash_for(1, 3)).ok());
  TickInputs back;
  History::Cursor c = h.cursor_at(1);
  h.read(c, back);
  EXPECT_EQ(back.events, std::vector<InputEvent>{InputEvent::ShiftUp});
}

TEST(Keyframes, BudgetThinsOldKeyframesAndKeepsFirstAndNewest) {
  const auto& reg = Env::get().registry;
  World w = make_world(Env::get().track, Env::get().params);
  KeyframeStore store;
  store.set_interval(10);
  Snapshot s;
  const uint64_t one = [&] { take_snapshot(reg, w, s); return s.memory_bytes() + 64; }();
  const uint64_t budget = one * 100;
  for (uint64_t t = 0; t <= 10000; t += 10) {
    w.tick = t;
    take_snapshot(reg, w, s);
    store.put(s, false);
    store.enforce_budget(budget);
    ASSERT_LE(store.memory_bytes(), budget);
  }
  EXPECT_GE(store.count(), 90u);
  ASSERT_NE(store.find(0), nullptr);
  ASSERT_NE(store.find(10000), nullptr);
  // The newest region is denser than the oldest: gaps grow with age.
  std::vector<uint64_t> ticks;
  for (const auto& [t, _] : store.frames()) ticks.push_back(t);
  const uint64_t old_gap = ticks[2] - ticks[1];
  const uint64_t new_gap = ticks[ticks.size() - 1] - ticks[ticks.size() - 2];
  EXPECT_GT(old_gap, new_gap);
  const Snapshot* k = store.at_or_before(5555);
  ASSERT_NE(k, nullptr);
  EXPECT_LE(k->tick, 5555u);
}

}  // namespace
}  // namespace tunesim::test
