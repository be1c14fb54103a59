#include "sim_server/transport/dds_writer_queues.hpp"

#include <algorithm>

namespace tunesim::transport {

DdsWriterQueues::Verdict DdsWriterQueues::admit(uint64_t writer, int64_t now_ns, bool behind) {
  auto it = writers_.find(writer);
  if (it == writers_.end()) {
    if (writers_.size() >= limits_.max_writers) {
      // Evict the least recently seen writer with nothing waiting (its bucket starts full again
      // should it come back: at most burst samples more than its rate, once).
      auto victim = writers_.end();
      for (auto w = writers_.begin(); w != writers_.end(); ++w)
        if (w->second.queue.empty() && (victim == writers_.end() || w->second.last_ns < victim->second.last_ns))
          victim = w;
      if (victim == writers_.end()) return Verdict::TooManyWriters;
      writers_.erase(victim);
    }
    it = writers_.emplace(writer, Writer{limits_.burst, now_ns, 0, {}, false}).first;
  }
  Writer& w = it->second;  // refilled when consulted: the same tokens as a continuous refill
  const double dt_s = static_cast<double>(std::max<int64_t>(0, now_ns - w.last_ns)) * 1e-9;
  w.tokens = std::min(limits_.burst, w.tokens + dt_s * limits_.rate_hz);
  w.last_ns = std::max(w.last_ns, now_ns);
  if (!behind && w.suspect_until_ns <= now_ns) return Verdict::Admit;
  if (w.tokens < 1) {
    w.suspect_until_ns = now_ns + static_cast<int64_t>(limits_.suspect_s * 1e9);
    return Verdict::RateLimited;
  }
  w.tokens -= 1;
  return Verdict::Admit;
}

bool DdsWriterQueues::push(uint64_t writer, Item item) {
  Writer& w = writers_[writer];  // admit() added it
  bool displaced = false;
  if (w.queue.size() >= limits_.queue_capacity) {
    w.queue.pop_front();
    --queued_;
    displaced = true;
  }
  w.queue.push_back(std::move(item));
  ++queued_;
  if (!w.in_turn) {
    w.in_turn = true;
    turn_.push_back(writer);
  }
  return displaced;
}

bool DdsWriterQueues::pop(Item* out) {
  while (!turn_.empty()) {
    const uint64_t id = turn_.front();
    turn_.pop_front();
    auto it = writers_.find(id);
    if (it == writers_.end()) continue;  // cannot happen: a writer in turn_ has samples, so it is never evicted
    if (it->second.queue.empty()) {
      it->second.in_turn = false;
      continue;
    }
    Writer& w = it->second;
    *out = std::move(w.queue.front());
    w.queue.pop_front();
    --queued_;
    if (w.queue.empty())
      w.in_turn = false;
    else
      turn_.push_back(id);
    return true;
  }
  return false;
}

}  // namespace tunesim::transport
