#pragma once
// Per-writer admission for the daemon's DDS control channels (INPUT, REQUEST, FRAME_REQUEST):
// a token bucket per writer (DDS publication handle) in front of a small queue per writer,
// from which the bus hands samples to its handlers one writer at a time in turn.
//
// Why: a reader's history is one FIFO shared by every writer, and DDS's flow control treats
// every writer alike, so during a flood a well-behaved client's sample waited behind the whole
// history (4,096 samples: ack p99 30-43 ms). DdsBus takes samples out of the history as they
// arrive (the history is only a hand-over buffer) and offers them here before anything is
// decoded or HMAC-checked: a flooder's excess costs a map lookup, and since the queues are
// served round-robin one writer's backlog never sits in front of another's sample.
//
// Bucket: rate_hz tokens per second up to burst, one per sample; a sample without a token is
// dropped (RateLimited). As in the LCM control reader (same constants), the bucket is consulted
// only while the reader is behind (its take came back full, so more samples wait) or for a
// writer found over its bucket in the last suspect_s: while the reader keeps up, a burst of one
// writer is not cut, and a flooder is limited from its first excess once seen. Queue: at most
// queue_capacity samples per writer (a take's worth); a full queue drops its oldest (the
// newest input is the one worth applying). At most max_writers writers are tracked; a new one then evicts the least
// recently seen writer whose queue is empty (or, if every queue holds samples, is refused).
// Not thread-safe: one thread (the DDS control reader) owns it.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <string>
#include <vector>

namespace tunesim::transport {

struct DdsWriterLimits {
  double rate_hz = 4000;      // per writer; > 0
  double burst = 200;         // >= 1
  size_t queue_capacity = 256;  // per writer; >= 1
  size_t max_writers = 256;     // >= 1; as many as the daemon tracks client ids (memory: 256 x 256 samples)
  double suspect_s = 10;        // after an excess, the bucket applies even when not behind
};

class DdsWriterQueues {
 public:
  struct Item {
    int channel = 0;           // the caller's channel index
    std::string channel_name;  // the caller's, when the index does not say it
    int64_t receive_time_ns = 0;
    std::vector<uint8_t> bytes;
  };
  enum class Verdict { Admit, RateLimited, TooManyWriters };

  explicit DdsWriterQueues(DdsWriterLimits limits) : limits_(limits) {}

  // Whether writer's sample may be queued, at now_ns (CLOCK_MONOTONIC); behind: the reader's
  // take came back full. Called before the sample is converted, so a refused sample costs
  // nothing more. TooManyWriters: max_writers are tracked and each has samples waiting.
  Verdict admit(uint64_t writer, int64_t now_ns, bool behind);
  // Queues a sample that admit() let in (for the same writer, before any other admit()).
  // Returns true when the writer's queue was full and its oldest sample was dropped for it.
  bool push(uint64_t writer, Item item);
  // The next sample, one writer at a time in turn (a writer with several waiting goes to the
  // back of the line after each). False when nothing waits.
  bool pop(Item* out);
  size_t queued() const { return queued_; }
  size_t writers() const { return writers_.size(); }

 private:
  struct Writer {
    double tokens = 0;
    int64_t last_ns = 0;
    int64_t suspect_until_ns = 0;
    std::deque<Item> queue;
    bool in_turn = false;  // in turn_ (has samples waiting)
  };

  DdsWriterLimits limits_;
  std::map<uint64_t, Writer> writers_;
  std::deque<uint64_t> turn_;  // writers with samples waiting, in serving order
  size_t queued_ = 0;
};

}  // namespace tunesim::transport
