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

namespace tunesim::app {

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
