// EVENTS budget: never more than 100 messages per second (after a burst of 10), nothing lost
// below the holding bound, and a held event names its tick.
#include <gtest/gtest.h>

#include "sim_server/app/event_budget.hpp"

namespace tunesim::app {
namespace {

tunesim::events_t tick_events(int64_t tick, int n) {
  tunesim::events_t ev{};
  ev.tick = tick;
  for (int i = 0; i < n; ++i) {
    tunesim::event_t e{};
    e.kind = 6;
    e.name = "NEWTON_NOT_CONVERGED";
    e.wheel = i;
    ev.events.push_back(e);
  }
  ev.count = n;
  return ev;
}

TEST(EventBudget, EveryTickWithEventsForFiveSecondsGivesAtMost100MessagesPerSecond) {
  EventBudget b;  // 100 Hz, burst 10
  int64_t messages = 0, events_out = 0;
  std::vector<int64_t> per_second(5, 0);
  const int64_t t0 = 1'000'000'000;
  for (int64_t tick = 0; tick < 5000; ++tick) {  // 1 kHz, 4 events each tick
    const int64_t now = t0 + tick * 1'000'000;
    auto m = b.offer(tick_events(tick, 4), now);
    if (!m) m = b.flush(now);
    if (m) {
      ++messages;
      ++per_second[tick / 1000];
      events_out += m->count;
      EXPECT_EQ(m->count, static_cast<int32_t>(m->events.size()));
      EXPECT_LE(m->count, 1024);
    }
  }
  // 10 burst + 100 per second: 510 over 5 s; each second at most 100 + the burst.
  EXPECT_LE(messages, 510);
  EXPECT_GE(messages, 490);
  for (int64_t n : per_second) EXPECT_LE(n, 110);
  // Held events go out with the next message: 20000 offered = out + still held + dropped.
  EXPECT_EQ(events_out + static_cast<int64_t>(b.held()) + b.take_dropped(), 20000);
}

TEST(EventBudget, AHeldEventCarriesItsTick) {
  EventBudget b(1, 1, 100);  // one message, then one per second
  const int64_t t0 = 1'000'000'000;
  ASSERT_TRUE(b.offer(tick_events(1, 1), t0).has_value());
  EXPECT_FALSE(b.offer(tick_events(2, 1), t0 + 1000).has_value());  // no token: held
  auto m = b.flush(t0 + 1'000'001'000);
  ASSERT_TRUE(m.has_value());
  ASSERT_EQ(m->events.size(), 1u);
  EXPECT_EQ(m->events[0].text, "{\"tick\":2}");
}

TEST(EventBudget, BeyondTheHoldingBoundEventsAreCountedAsDropped) {
  EventBudget b(1, 1, 10);
  const int64_t t0 = 1'000'000'000;
  b.offer(tick_events(0, 1), t0);
  for (int i = 1; i <= 5; ++i) b.offer(tick_events(i, 4), t0 + i);  // 20 offered, 10 held
  EXPECT_EQ(b.held(), 10u);
  EXPECT_EQ(b.take_dropped(), 10);
}

}  // namespace
}  // namespace tunesim::app
