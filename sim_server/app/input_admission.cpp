#include "sim_server/app/input_admission.hpp"

#include <algorithm>

namespace tunesim::app {

namespace {
// Refills a bucket for the time since it was last used; true (and one token less) when one is left.
bool take_token(double& tokens, int64_t& last_ns, int64_t now_ns, double rate_hz, double burst) {
  if (now_ns > last_ns) {
    tokens = std::min(burst, tokens + static_cast<double>(now_ns - last_ns) * 1e-9 * rate_hz);
    last_ns = now_ns;
  }
  if (tokens < 1.0) return false;
  tokens -= 1.0;
  return true;
}
}  // namespace

// ---------------------------------------------------------------- ClientBuckets

ClientBuckets::ClientBuckets(double rate_hz, double burst, size_t max_clients)
    : rate_hz_(rate_hz), burst_(std::max(1.0, burst)), max_clients_(std::max<size_t>(1, max_clients)) {}

bool ClientBuckets::take(const std::string& client_id, int64_t now_ns) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = buckets_.find(client_id);
  if (it == buckets_.end()) {
    if (buckets_.size() >= max_clients_) {
      buckets_.erase(lru_.front());
      lru_.pop_front();
    }
    lru_.push_back(client_id);
    it = buckets_.emplace(client_id, Bucket{burst_, now_ns, std::prev(lru_.end())}).first;
  } else {
    lru_.splice(lru_.end(), lru_, it->second.lru);
  }
  return take_token(it->second.tokens, it->second.last_ns, now_ns, rate_hz_, burst_);
}

size_t ClientBuckets::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return buckets_.size();
}

// ---------------------------------------------------------------- InputAdmission

InputAdmission::InputAdmission(AdmissionLimits limits, ServerStats& stats) : limits_(limits), stats_(stats) {
  limits_.burst = std::max(1.0, limits_.burst);
  limits_.queue_per_client = std::max<size_t>(1, limits_.queue_per_client);
  limits_.max_clients = std::max<size_t>(1, limits_.max_clients);
  limits_.max_per_update = std::max<size_t>(1, limits_.max_per_update);
}

InputAdmission::Client* InputAdmission::find_or_add(const std::string& id, int64_t now_ns) {
  auto it = clients_.find(id);
  if (it != clients_.end()) {
    lru_.splice(lru_.end(), lru_, it->second.lru);
    return &it->second;
  }
  if (clients_.size() >= limits_.max_clients) {
    // Forget the least recently seen client, unless it still has inputs waiting.
    auto victim = clients_.find(lru_.front());
    if (!victim->second.queue.empty()) return nullptr;
    clients_.erase(victim);
    lru_.pop_front();
  }
  lru_.push_back(id);
  Client& c = clients_[id];
  c.tokens = limits_.burst;
  c.last_ns = now_ns;
  c.lru = std::prev(lru_.end());
  return &c;
}

InputAdmission::Offer InputAdmission::offer(tunesim::input_t&& in, int64_t receive_ns, int64_t now_ns) {
  if (now_ns - receive_ns > limits_.max_age_ns) {  // waited too long in the transport already
    stats_.drop("stale_input");
    return Offer::Stale;
  }
  std::lock_guard<std::mutex> lock(mutex_);
  Client* c = find_or_add(in.client_id, now_ns);
  if (c == nullptr) {
    stats_.drop("too_many_clients.INPUT");
    return Offer::TooManyClients;
  }
  if (!take_token(c->tokens, c->last_ns, now_ns, limits_.rate_hz, limits_.burst)) {
    stats_.drop("rate_limited.INPUT");
    return Offer::RateLimited;
  }
  if (c->queue.size() >= limits_.queue_per_client) {
    c->queue.pop_front();
    --pending_;
    stats_.drop("queue_full.INPUT");
  }
  const std::string& id = *c->lru;
  c->queue.push_back(Item{std::move(in), receive_ns});
  ++pending_;
  if (!c->ready) {
    c->ready = true;
    ready_.push_back(id);
  }
  return Offer::Queued;
}

bool InputAdmission::take(int64_t now_ns, std::vector<Item>& out) {
  std::lock_guard<std::mutex> lock(mutex_);
  size_t taken = 0;
  int64_t stale = 0;
  while (taken < limits_.max_per_update && !ready_.empty()) {
    const std::string id = std::move(ready_.front());
    ready_.pop_front();
    auto it = clients_.find(id);
    if (it == clients_.end()) continue;
    Client& c = it->second;
    c.ready = false;
    while (!c.queue.empty() && now_ns - c.queue.front().receive_ns > limits_.max_age_ns) {
      c.queue.pop_front();
      --pending_;
      ++stale;
    }
    if (c.queue.empty()) continue;
    out.push_back(std::move(c.queue.front()));
    c.queue.pop_front();
    --pending_;
    ++taken;
    if (!c.queue.empty()) {
      c.ready = true;
      ready_.push_back(id);
    }
  }
  if (stale > 0) stats_.drop("stale_input", stale);
  return pending_ > 0;
}

size_t InputAdmission::pending() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return pending_;
}

size_t InputAdmission::clients() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return clients_.size();
}

}  // namespace tunesim::app
