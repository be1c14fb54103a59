#include "sim_server/app/server_stats.hpp"

#include <algorithm>
#include <cstdint>

namespace tunesim::app {

Percentiles percentiles_ms(std::vector<int64_t>& s) {
  Percentiles p;
  p.samples = s.size();
  if (s.empty()) return p;
  std::sort(s.begin(), s.end());
  auto rank = [&](double q) {
    size_t i = static_cast<size_t>(q * static_cast<double>(s.size()));
    if (i >= s.size()) i = s.size() - 1;
    return static_cast<double>(s[i]) / 1e6;
  };
  p.p50_ms = rank(0.50);
  p.p99_ms = rank(0.99);
  p.max_ms = static_cast<double>(s.back()) / 1e6;
  return p;
}

void ReasonCounters::add(const std::string& reason, int64_t n) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = counts_.find(reason);
  if (it == counts_.end()) {
    if (counts_.size() >= kMaxReasons - 1) it = counts_.try_emplace("other", 0).first;
    else it = counts_.emplace(reason, 0).first;
  }
  // Saturating: a counter never wraps, whatever a flood does.
  it->second = n > INT64_MAX - it->second ? INT64_MAX : it->second + n;
}

int64_t ReasonCounters::get(const std::string& reason) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = counts_.find(reason);
  return it == counts_.end() ? 0 : it->second;
}

std::vector<std::pair<std::string, int64_t>> ReasonCounters::snapshot() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return {counts_.begin(), counts_.end()};
}

void ServerStats::add_lateness_ns(int64_t ns) {
  std::lock_guard<std::mutex> lock(lateness_mutex_);
  if (lateness_ns_.size() < 1000000) lateness_ns_.push_back(ns);
}

std::vector<int64_t> ServerStats::take_lateness() {
  std::vector<int64_t> out;
  std::lock_guard<std::mutex> lock(lateness_mutex_);
  out.swap(lateness_ns_);
  return out;
}

void ServerStats::saw_client(const std::string& id) {
  std::lock_guard<std::mutex> lock(clients_mutex_);
  if (clients_.size() < 100000) clients_.insert(id);
  if (!recent_.empty() && recent_.back() == id) return;
  auto it = std::find(recent_.begin(), recent_.end(), id);
  if (it != recent_.end()) recent_.erase(it);
  recent_.push_back(id);
  while (recent_.size() > 64) recent_.pop_front();
}

int32_t ServerStats::clients_seen() const {
  std::lock_guard<std::mutex> lock(clients_mutex_);
  return static_cast<int32_t>(clients_.size());
}

std::vector<std::string> ServerStats::recent_clients() const {
  std::lock_guard<std::mutex> lock(clients_mutex_);
  return {recent_.begin(), recent_.end()};
}

}  // namespace tunesim::app
