#pragma once
// Admission of decoded, validated (and authenticated) client messages ahead of the sim thread.
// One socket and one sim thread serve every client: without a bound per sender, one flooding
// client fills the queues and every other client's inputs wait seconds behind it. Here:
//  - a token bucket per client id (rate_hz sustained, burst deep): over it, dropped "rate_limited";
//  - a short queue per client (oldest dropped "queue_full.INPUT" when full: the newest control wins);
//  - the sim thread takes at most max_per_update inputs per update, round robin over clients,
//    and drops any that would apply more than max_age_ns after it reached the host ("stale_input");
//  - at most max_clients ids are tracked; the least recently seen idle one makes room for a new one.
// Wall time is used only to decide what is dropped before it reaches the world; what is applied,
// and in which order, is what the replay records, so determinism is unaffected.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <list>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include <tunesim/input_t.hpp>

#include "sim_server/app/server_stats.hpp"

namespace tunesim::app {

struct AdmissionLimits {
  double rate_hz = 2000;          // sustained messages per second per client (> 0)
  double burst = 200;             // bucket depth, messages (>= 1)
  size_t queue_per_client = 32;   // inputs waiting per client (>= 1)
  size_t max_clients = 256;       // client ids tracked at once (>= 1)
  int64_t max_age_ns = 100'000'000;  // an input older than this when it would apply is stale
  size_t max_per_update = 32;     // inputs handed to the sim thread per update (>= 1)
};

// Token buckets by client id, bounded in count (any thread; internally locked).
class ClientBuckets {
 public:
  ClientBuckets(double rate_hz, double burst, size_t max_clients);
  // True when client_id may send one more message at now_ns (and takes the token).
  // A new id when the table is full replaces the least recently seen one.
  bool take(const std::string& client_id, int64_t now_ns);
  size_t size() const;

 private:
  struct Bucket {
    double tokens = 0;
    int64_t last_ns = 0;
    std::list<std::string>::iterator lru;
  };
  double rate_hz_, burst_;
  size_t max_clients_;
  mutable std::mutex mutex_;
  std::map<std::string, Bucket> buckets_;
  std::list<std::string> lru_;  // least recently seen first
};

class InputAdmission {
 public:
  struct Item {
    tunesim::input_t input;
    int64_t receive_ns = 0;  // CLOCK_MONOTONIC when it reached the host
  };
  enum class Offer { Queued, Stale, RateLimited, TooManyClients };

  // Drops are counted in reasons (and the dropped total) of stats.
  InputAdmission(AdmissionLimits limits, ServerStats& stats);

  // Bus thread. Queued also when it pushed out the client's oldest waiting input (counted).
  Offer offer(tunesim::input_t&& in, int64_t receive_ns, int64_t now_ns);
  // Sim thread. Appends at most max_per_update fresh inputs to out, one client at a time in
  // turn; stale ones are dropped (counted). Returns whether inputs are still waiting.
  bool take(int64_t now_ns, std::vector<Item>& out);
  size_t pending() const;
  size_t clients() const;
  const AdmissionLimits& limits() const { return limits_; }

 private:
  struct Client {
    std::deque<Item> queue;
    double tokens = 0;
    int64_t last_ns = 0;
    bool ready = false;  // in ready_
    std::list<std::string>::iterator lru;
  };
  Client* find_or_add(const std::string& id, int64_t now_ns);

  AdmissionLimits limits_;
  ServerStats& stats_;
  mutable std::mutex mutex_;
  std::map<std::string, Client> clients_;
  std::list<std::string> lru_;      // least recently offered first
  std::deque<std::string> ready_;   // clients with queued inputs, in service order
  size_t pending_ = 0;
};

}  // namespace tunesim::app
