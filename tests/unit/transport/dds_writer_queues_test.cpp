// DdsWriterQueues: each writer's bucket (consulted while the reader is behind, and for a writer
// recently over it) holds its own rate and burst whatever the others do,
// a backlogged writer never delays another's sample by more than one sample of its own, a full
// queue keeps the newest samples, and the number of writers tracked stays bounded.
#include "sim_server/transport/dds_writer_queues.hpp"

#include <gtest/gtest.h>

namespace tunesim::transport {
namespace {

DdsWriterQueues::Item item(int tag) {
  DdsWriterQueues::Item i;
  i.channel = 0;
  i.receive_time_ns = tag;
  i.bytes = {static_cast<uint8_t>(tag)};
  return i;
}

TEST(DdsWriterQueues, BucketGivesBurstThenRate) {
  DdsWriterLimits l;
  l.rate_hz = 1000;
  l.burst = 10;
  DdsWriterQueues q(l);
  // At one instant a new writer has exactly the burst: 10 admitted, the 11th refused.
  int admitted = 0;
  for (int i = 0; i < 20; ++i) admitted += q.admit(7, 0, true) == DdsWriterQueues::Verdict::Admit;
  EXPECT_EQ(admitted, 10);
  // 5 ms later at 1000/s: 5 tokens (1000 * 0.005), so 5 more and no sixth.
  admitted = 0;
  for (int i = 0; i < 20; ++i) admitted += q.admit(7, 5'000'000, true) == DdsWriterQueues::Verdict::Admit;
  EXPECT_EQ(admitted, 5);
  // Another writer is not affected by writer 7's empty bucket.
  EXPECT_EQ(q.admit(8, 5'000'000, true), DdsWriterQueues::Verdict::Admit);
  // After a long pause the bucket is full again, never more than the burst: 10, not 1000.
  admitted = 0;
  for (int i = 0; i < 50; ++i) admitted += q.admit(7, 1'000'000'000, true) == DdsWriterQueues::Verdict::Admit;
  EXPECT_EQ(admitted, 10);
}

TEST(DdsWriterQueues, BucketAppliesWhileBehindAndThenToAWriterFoundOverIt) {
  DdsWriterLimits l;
  l.rate_hz = 1000;
  l.burst = 10;
  l.suspect_s = 10;
  DdsWriterQueues q(l);
  // While the reader keeps up, a burst of 100 from one writer is not cut.
  int admitted = 0;
  for (int i = 0; i < 100; ++i) admitted += q.admit(1, 0, false) == DdsWriterQueues::Verdict::Admit;
  EXPECT_EQ(admitted, 100);
  // Behind: the bucket (full: those 100 took no tokens) gives its burst of 10, then refuses.
  admitted = 0;
  for (int i = 0; i < 20; ++i) admitted += q.admit(1, 0, true) == DdsWriterQueues::Verdict::Admit;
  EXPECT_EQ(admitted, 10);
  // Found over it, writer 1 stays limited for 10 s even when the reader keeps up: 1 s later
  // it has 1000/s x 1 s = 1000 tokens, capped at the burst of 10.
  admitted = 0;
  for (int i = 0; i < 20; ++i) admitted += q.admit(1, 1'000'000'000, false) == DdsWriterQueues::Verdict::Admit;
  EXPECT_EQ(admitted, 10);
  // A writer never over its bucket is not limited while the reader keeps up.
  admitted = 0;
  for (int i = 0; i < 50; ++i) admitted += q.admit(2, 1'000'000'000, false) == DdsWriterQueues::Verdict::Admit;
  EXPECT_EQ(admitted, 50);
  // Writer 1's last refusal was at 1 s, so it is limited until 11 s and free after.
  admitted = 0;
  for (int i = 0; i < 50; ++i) admitted += q.admit(1, 11'000'000'001, false) == DdsWriterQueues::Verdict::Admit;
  EXPECT_EQ(admitted, 50);
}

TEST(DdsWriterQueues, RoundRobinPutsAQuietWritersSampleAheadOfABacklog) {
  DdsWriterLimits l;
  l.queue_capacity = 100;
  DdsWriterQueues q(l);
  // Writer 1 has 50 samples waiting, then writer 2 sends one.
  for (int i = 0; i < 50; ++i) {
    ASSERT_EQ(q.admit(1, 0, true), DdsWriterQueues::Verdict::Admit);
    EXPECT_FALSE(q.push(1, item(i)));
  }
  ASSERT_EQ(q.admit(2, 0, true), DdsWriterQueues::Verdict::Admit);
  EXPECT_FALSE(q.push(2, item(200)));
  EXPECT_EQ(q.queued(), 51u);
  // Served in turn: writer 1's oldest (0), then writer 2's sample, then the rest of writer 1.
  DdsWriterQueues::Item out;
  ASSERT_TRUE(q.pop(&out));
  EXPECT_EQ(out.bytes[0], 0);
  ASSERT_TRUE(q.pop(&out));
  EXPECT_EQ(out.bytes[0], 200);
  for (int i = 1; i < 50; ++i) {
    ASSERT_TRUE(q.pop(&out));
    EXPECT_EQ(out.bytes[0], i);  // each writer's own samples stay in order
  }
  EXPECT_FALSE(q.pop(&out));
  EXPECT_EQ(q.queued(), 0u);
}

TEST(DdsWriterQueues, FullQueueDropsItsOldest) {
  DdsWriterLimits l;
  l.queue_capacity = 4;
  DdsWriterQueues q(l);
  int displaced = 0;
  for (int i = 0; i < 10; ++i) {
    ASSERT_EQ(q.admit(1, 0, true), DdsWriterQueues::Verdict::Admit);
    displaced += q.push(1, item(i));
  }
  EXPECT_EQ(displaced, 6);  // 10 pushed into 4 places
  EXPECT_EQ(q.queued(), 4u);
  DdsWriterQueues::Item out;
  for (int i = 6; i < 10; ++i) {  // the newest four remain
    ASSERT_TRUE(q.pop(&out));
    EXPECT_EQ(out.bytes[0], i);
  }
}

TEST(DdsWriterQueues, WritersTrackedStayBounded) {
  DdsWriterLimits l;
  l.max_writers = 3;
  DdsWriterQueues q(l);
  // Three writers, each with a sample waiting: a fourth finds no slot.
  for (uint64_t w = 1; w <= 3; ++w) {
    ASSERT_EQ(q.admit(w, static_cast<int64_t>(w), true), DdsWriterQueues::Verdict::Admit);
    q.push(w, item(static_cast<int>(w)));
  }
  EXPECT_EQ(q.admit(4, 10, true), DdsWriterQueues::Verdict::TooManyWriters);
  // Once the queues are served, the least recently seen writer (1) makes room for writer 4.
  DdsWriterQueues::Item out;
  while (q.pop(&out)) {
  }
  EXPECT_EQ(q.admit(4, 10, true), DdsWriterQueues::Verdict::Admit);
  EXPECT_EQ(q.writers(), 3u);
  // Writer 2 is still tracked: its bucket was not reset (burst 200, one token used).
  int admitted = 0;
  for (int i = 0; i < 300; ++i) admitted += q.admit(2, 10, true) == DdsWriterQueues::Verdict::Admit;
  EXPECT_EQ(admitted, 199);
}

}  // namespace
}  // namespace tunesim::transport
