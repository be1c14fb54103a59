#pragma once
// Idempotent requests: remembers the reply of every (client_id, request_id) pair, bounded to
// the most recent kCapacity pairs (oldest evicted first). Thread-safe.
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <utility>

#include <tunesim/reply_t.hpp>
#include <tunesim/request_t.hpp>

namespace tunesim::app {

// The reply to r: its client, request id and kind, with the outcome; an empty payload is "{}".
inline tunesim::reply_t make_reply(const tunesim::request_t& r, bool ok, const std::string& error, int64_t tick,
                                   const std::string& payload_json) {
  tunesim::reply_t rep;
  rep.client_id = r.client_id;
  rep.request_id = r.request_id;
  rep.kind = r.kind;
  rep.ok = ok;
  rep.error = error;
  rep.tick = tick;
  rep.payload_json = payload_json.empty() ? "{}" : payload_json;
  return rep;
}

class ReplyCache {
 public:
  static constexpr size_t kCapacity = 4096;
  enum class Lookup {
    New,      // first time: the caller handles it and later calls complete()
    Pending,  // being handled (e.g. a STEP not finished): its reply will come, ignore the repeat
    Done,     // answered before: *cached holds the reply to send again
  };
  Lookup begin(const std::string& client_id, int64_t request_id, tunesim::reply_t* cached);
  void complete(const tunesim::reply_t& reply);
  size_t size() const;

 private:
  using Key = std::pair<std::string, int64_t>;
  mutable std::mutex mutex_;
  std::map<Key, std::optional<tunesim::reply_t>> replies_;
  std::deque<Key> order_;
};

}  // namespace tunesim::app
