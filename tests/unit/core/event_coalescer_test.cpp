// Event coalescing: a condition reported on every tick it holds becomes one start event and one
// end event carrying the ticks it lasted. Expected ticks are worked by hand in each test from
// the rule "ends once absent for 0.1 s of sim time" (100 ticks at dt = 1 ms, 10 at dt = 10 ms).
#include <gtest/gtest.h>

#include <vector>

#include "sim_server/core/event_coalescer.hpp"

namespace tunesim {
namespace {

struct Seen {
  uint64_t tick;
  SimEvent event;
};

// Runs ticks 1..n; raw(tick) gives physics' report for that tick, blocker(tick) the contact.
template <class Raw, class Blocker>
std::vector<Seen> run(EventCoalescerState& s, uint64_t n, double dt, Raw raw, Blocker blocker) {
  std::vector<Seen> out;
  for (uint64_t t = 1; t <= n; ++t) {
    TickReport r;
    r.events = raw(t);
    coalesce_events(s, t, dt, blocker(t), r);
    for (const SimEvent& e : r.events) out.push_back({t, e});
  }
  return out;
}
auto no_blocker = [](uint64_t) { return false; };

TEST(EventCoalescer, QuietTicksAreOneTenthOfASecond) {
  EXPECT_EQ(end_quiet_ticks(0.001), 100u);
  EXPECT_EQ(end_quiet_ticks(0.01), 10u);
  EXPECT_EQ(end_quiet_ticks(0.5), 1u);
}

TEST(EventCoalescer, TenTicksNotConvergedAreOneStartAndOneEndWithTen) {
  EventCoalescerState s;
  auto seen = run(s, 300, 0.001, [](uint64_t t) {
    std::vector<SimEvent> v;
    if (t <= 10) v.push_back({SimEventKind::NewtonNotConverged, 0, 12});
    return v;
  }, no_blocker);
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[0].tick, 1u);
  EXPECT_EQ(seen[0].event.kind, SimEventKind::NewtonNotConverged);
  EXPECT_EQ(seen[0].event.wheel, 0);
  EXPECT_EQ(seen[0].event.value, 12);
  // Last seen at tick 10; absent for 100 ticks at tick 110.
  EXPECT_EQ(seen[1].tick, 110u);
  EXPECT_EQ(seen[1].event.kind, SimEventKind::NewtonConverged);
  EXPECT_EQ(seen[1].event.value, 10);
  EXPECT_EQ(s.newton_failure_ticks, 10u);
  EXPECT_EQ(s.events_folded, 9u);
}

TEST(EventCoalescer, AllFourWheelsEveryTickForFiveSecondsAreEightEvents) {
  EventCoalescerState s;
  auto seen = run(s, 6000, 0.001, [](uint64_t t) {
    std::vector<SimEvent> v;
    if (t <= 5000)
      for (int w = 0; w < 4; ++w) v.push_back({SimEventKind::NewtonNotConverged, w, 20});
    return v;
  }, no_blocker);
  ASSERT_EQ(seen.size(), 8u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(seen[i].tick, 1u);
  for (int i = 4; i < 8; ++i) {
    EXPECT_EQ(seen[i].tick, 5100u);
    EXPECT_EQ(seen[i].event.value, 5000);
  }
  EXPECT_EQ(s.newton_failure_ticks, 20000u);
}

TEST(EventCoalescer, AFlickeringClampIsOneConditionNotHundreds) {
  EventCoalescerState s;
  // Binding on odd ticks 1..199: never absent 10 ticks at dt = 10 ms until after 199.
  auto seen = run(s, 400, 0.01, [](uint64_t t) {
    std::vector<SimEvent> v;
    if (t % 2 == 1 && t < 200) v.push_back({SimEventKind::DamperClamp, -1, 0});
    return v;
  }, no_blocker);
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[0].event.kind, SimEventKind::DamperClamp);
  EXPECT_EQ(seen[1].event.kind, SimEventKind::DamperClampEnded);
  EXPECT_EQ(seen[1].tick, 209u);         // last seen 199, + 10
  EXPECT_EQ(seen[1].event.value, 199);   // ticks 1..199
  EXPECT_EQ(s.damper_clamp_ticks, 100u); // the odd ticks
}

TEST(EventCoalescer, GripIsALevelBetweenItsEdges) {
  EventCoalescerState s;
  auto seen = run(s, 200, 0.001, [](uint64_t t) {
    std::vector<SimEvent> v;
    if (t == 3) v.push_back({SimEventKind::GripLost, 2, 0.4});
    if (t == 8) v.push_back({SimEventKind::GripRegained, 2, 0.1});
    return v;
  }, no_blocker);
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[0].tick, 3u);
  EXPECT_EQ(seen[0].event.kind, SimEventKind::GripLost);
  EXPECT_EQ(seen[0].event.value, 0.4);
  EXPECT_EQ(seen[1].event.kind, SimEventKind::GripRegained);
  EXPECT_EQ(seen[1].tick, 107u);   // sliding on ticks 3..7
  EXPECT_EQ(seen[1].event.value, 5);
  EXPECT_EQ(s.grip_loss_ticks, 5u);
}

TEST(EventCoalescer, BlockerContactStartsWithTheHitAndEndsWithTheContact) {
  EventCoalescerState s;
  auto seen = run(s, 300, 0.001, [](uint64_t t) {
    std::vector<SimEvent> v;
    if (t == 20) v.push_back({SimEventKind::BlockerHit, -1, 3.5});
    return v;
  }, [](uint64_t t) { return t >= 20 && t < 70; });
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[0].tick, 20u);
  EXPECT_EQ(seen[0].event.kind, SimEventKind::BlockerHit);
  EXPECT_EQ(seen[0].event.value, 3.5);
  EXPECT_EQ(seen[1].tick, 169u);   // last contact at 69
  EXPECT_EQ(seen[1].event.kind, SimEventKind::BlockerContactEnded);
  EXPECT_EQ(seen[1].event.value, 50);
}

TEST(EventCoalescer, AResetEndsEveryConditionAtOnceAndOtherEventsPassInOrder) {
  EventCoalescerState s;
  auto seen = run(s, 10, 0.001, [](uint64_t t) {
    std::vector<SimEvent> v;
    if (t <= 5) v.push_back({SimEventKind::NewtonNotConverged, 1, 20});
    if (t == 4) v.push_back({SimEventKind::GearShift, -1, 2});
    if (t == 6) v.push_back({SimEventKind::CarReset, -1, 0});
    return v;
  }, no_blocker);
  ASSERT_EQ(seen.size(), 4u);
  EXPECT_EQ(seen[0].event.kind, SimEventKind::NewtonNotConverged);
  EXPECT_EQ(seen[1].tick, 4u);
  EXPECT_EQ(seen[1].event.kind, SimEventKind::GearShift);
  EXPECT_EQ(seen[2].tick, 6u);
  EXPECT_EQ(seen[2].event.kind, SimEventKind::CarReset);
  EXPECT_EQ(seen[3].tick, 6u);
  EXPECT_EQ(seen[3].event.kind, SimEventKind::NewtonConverged);
  EXPECT_EQ(seen[3].event.value, 5);
}

}  // namespace
}  // namespace tunesim
