#pragma once
// Counters and timing windows the daemon reports in STATUS. Counters are atomics (any thread);
// the lateness window is filled by the sim thread and drained once a second.
#include <atomic>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <vector>

namespace tunesim::app {

struct Percentiles {
  double p50_ms = 0, p99_ms = 0, max_ms = 0;
  size_t samples = 0;
};
// Nearest-rank percentiles of nanosecond samples (sorts the vector).
Percentiles percentiles_ms(std::vector<int64_t>& samples_ns);

// Messages that changed nothing, counted by reason (any thread). One home for every
// "dropped / malformed / rejected because ..." count that STATUS reports: a reason is a short
// dotted name, e.g. "malformed.INPUT", "stale_input", "auth.bad_tag". At most kMaxReasons
// distinct reasons (later ones fold into "other") so a hostile sender cannot grow it.
class ReasonCounters {
 public:
  static constexpr size_t kMaxReasons = 64;
  void add(const std::string& reason, int64_t n = 1);
  int64_t get(const std::string& reason) const;
  std::vector<std::pair<std::string, int64_t>> snapshot() const;  // sorted by reason

 private:
  mutable std::mutex mutex_;
  std::map<std::string, int64_t> counts_;
};

// counter += n, stopping at INT64_MAX (a spoofed seq gap must not wrap the count).
inline void add_saturating(std::atomic<int64_t>& counter, int64_t n) {
  int64_t cur = counter.load();
  while (!counter.compare_exchange_weak(cur, n > INT64_MAX - cur ? INT64_MAX : cur + n)) {
  }
}

class ServerStats {
 public:
  std::atomic<int64_t> messages_received{0};
  std::atomic<int64_t> inputs_applied{0};
  std::atomic<int64_t> requests_handled{0};
  std::atomic<int64_t> requests_repeated{0};
  std::atomic<int64_t> malformed{0};
  std::atomic<int64_t> rejected{0};
  std::atomic<int64_t> dropped{0};
  ReasonCounters reasons;  // the same messages as malformed / rejected / dropped, by reason
  // n messages dropped for reason: the dropped total and its reason together.
  void drop(const std::string& reason, int64_t n = 1) {
    add_saturating(dropped, n);
    reasons.add(reason, n);
  }

  // Sim thread: one lateness sample per rate-limited tick.
  void add_lateness_ns(int64_t ns);
  // Status thread: the samples since the last call.
  std::vector<int64_t> take_lateness();

  void saw_client(const std::string& id);
  int32_t clients_seen() const;
  std::vector<std::string> recent_clients() const;  // at most 64, most recent last

 private:
  std::mutex lateness_mutex_;
  std::vector<int64_t> lateness_ns_;
  mutable std::mutex clients_mutex_;
  std::set<std::string> clients_;  // bounded to 100000 ids
  std::deque<std::string> recent_;
};

}  // namespace tunesim::app
