// Input admission: per-client rate limits, bounded per-client queues, round-robin service,
// stale inputs dropped, bounded client table; every drop counted by reason.
#include <gtest/gtest.h>

#include "sim_server/app/input_admission.hpp"

namespace tunesim::app {
namespace {

constexpr int64_t kMs = 1'000'000;

tunesim::input_t input(const std::string& id, int64_t seq) {
  tunesim::input_t in{};
  in.client_id = id;
  in.seq = seq;
  return in;
}

int64_t reason_sum(const ServerStats& s) {
  int64_t n = 0;
  for (auto& [r, c] : s.reasons.snapshot()) n += c;
  return n;
}

TEST(InputAdmission, OneClientIsHeldToItsRateAndBurst) {
  ServerStats stats;
  AdmissionLimits lim;  // 2000 Hz, burst 200
  lim.queue_per_client = 100000;
  InputAdmission a(lim, stats);
  // 1000 offers spread over 100 ms: the bucket allows its 200 burst + 2000/s * 0.1 s = 200 refilled.
  int queued = 0;
  const int64_t t0 = 1000 * kMs;
  for (int i = 0; i < 1000; ++i) {
    const int64_t now = t0 + i * 100'000;  // every 0.1 ms
    queued += a.offer(input("flood", i), now, now) == InputAdmission::Offer::Queued;
  }
  EXPECT_GE(queued, 390);
  EXPECT_LE(queued, 401);
  EXPECT_EQ(stats.reasons.get("rate_limited.INPUT"), 1000 - queued);
  EXPECT_EQ(reason_sum(stats), stats.dropped.load());
}

TEST(InputAdmission, QueuePerClientKeepsTheNewestAndCountsTheRest) {
  ServerStats stats;
  AdmissionLimits lim;
  lim.queue_per_client = 32;
  InputAdmission a(lim, stats);
  const int64_t now = 5000 * kMs;
  for (int i = 0; i < 100; ++i) a.offer(input("c", i), now, now);  // within the 200 burst
  EXPECT_EQ(a.pending(), 32u);
  EXPECT_EQ(stats.reasons.get("queue_full.INPUT"), 68);
  std::vector<InputAdmission::Item> out;
  while (a.take(now, out)) {
  }
  ASSERT_EQ(out.size(), 32u);
  EXPECT_EQ(out.front().input.seq, 68);  // the oldest 68 were pushed out
  EXPECT_EQ(out.back().input.seq, 99);
}

TEST(InputAdmission, AFloodingClientCannotDelayAnotherBeyondOneRound) {
  ServerStats stats;
  AdmissionLimits lim;  // 32 per update, round robin
  InputAdmission a(lim, stats);
  const int64_t now = 5000 * kMs;
  for (int k = 0; k < 4; ++k)
    for (int i = 0; i < 200; ++i) a.offer(input("flood-" + std::to_string(k), i), now, now);
  a.offer(input("good", 0), now, now);
  std::vector<InputAdmission::Item> out;
  a.take(now, out);
  ASSERT_EQ(out.size(), 32u);
  // Service order is one per client in turn: the good client's one input is within the first 5.
  int pos = -1;
  for (size_t i = 0; i < out.size(); ++i)
    if (out[i].input.client_id == "good") pos = static_cast<int>(i);
  EXPECT_GE(pos, 0);
  EXPECT_LT(pos, 5);
}

TEST(InputAdmission, InputsOlderThan100msAreDroppedNotApplied) {
  ServerStats stats;
  InputAdmission a(AdmissionLimits{}, stats);
  const int64_t now = 5000 * kMs;
  // Already 150 ms old when read from the transport.
  EXPECT_EQ(a.offer(input("c", 0), now - 150 * kMs, now), InputAdmission::Offer::Stale);
  // Fresh when read, but the sim thread gets to it 101 ms after it arrived.
  EXPECT_EQ(a.offer(input("c", 1), now, now), InputAdmission::Offer::Queued);
  EXPECT_EQ(a.offer(input("c", 2), now + 50 * kMs, now + 50 * kMs), InputAdmission::Offer::Queued);
  std::vector<InputAdmission::Item> out;
  a.take(now + 101 * kMs, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].input.seq, 2);
  EXPECT_EQ(stats.reasons.get("stale_input"), 2);
  EXPECT_EQ(stats.dropped.load(), 2);
}

TEST(InputAdmission, ClientTableIsBoundedAndForgetsIdleClientsFirst) {
  ServerStats stats;
  AdmissionLimits lim;
  lim.max_clients = 8;
  InputAdmission a(lim, stats);
  const int64_t now = 5000 * kMs;
  std::vector<InputAdmission::Item> out;
  for (int i = 0; i < 20; ++i) {  // served at once: idle clients make room for new ones
    EXPECT_EQ(a.offer(input("id-" + std::to_string(i), 0), now, now), InputAdmission::Offer::Queued);
    a.take(now, out);
  }
  EXPECT_EQ(a.clients(), 8u);
  for (int i = 0; i < 8; ++i) a.offer(input("busy-" + std::to_string(i), 0), now, now);  // all 8 now wait
  EXPECT_EQ(a.offer(input("newcomer", 0), now, now), InputAdmission::Offer::TooManyClients);
  EXPECT_EQ(stats.reasons.get("too_many_clients.INPUT"), 1);
  EXPECT_EQ(a.clients(), 8u);
}

TEST(ClientBuckets, RateLimitsPerIdAndBoundsTheTable) {
  ClientBuckets b(100, 10, 4);
  const int64_t now = 1000 * kMs;
  int ok = 0;
  for (int i = 0; i < 50; ++i) ok += b.take("a", now);
  EXPECT_EQ(ok, 10);                  // the burst, no time passed
  EXPECT_TRUE(b.take("b", now));      // another id has its own bucket
  EXPECT_TRUE(b.take("a", now + 11 * kMs));  // 100 Hz: one token back after 10 ms
  for (int i = 0; i < 10; ++i) b.take("id" + std::to_string(i), now);
  EXPECT_EQ(b.size(), 4u);
}

}  // namespace
}  // namespace tunesim::app
