#include "sim_server/app/event_budget.hpp"

#include <algorithm>
#include <string>

namespace tunesim::app {

namespace {
// A held event names its tick: {"tick":T} alone, or prepended to the JSON text it had.
void stamp_tick(tunesim::event_t& e, int64_t tick) {
  const std::string t = "\"tick\":" + std::to_string(tick);
  if (e.text.empty()) e.text = "{" + t + "}";
  else if (e.text.front() == '{' && e.text.find("\"tick\"") == std::string::npos)
    e.text = "{" + t + (e.text.size() > 2 ? "," : "") + e.text.substr(1);
}
}  // namespace

EventBudget::EventBudget(double rate_hz, double burst, size_t max_held)
    : rate_hz_(rate_hz), burst_(std::max(1.0, burst)), max_held_(max_held), tokens_(burst_) {}

bool EventBudget::take_token(int64_t now_ns) {
  if (last_ns_ == 0) last_ns_ = now_ns;
  if (now_ns > last_ns_) {
    tokens_ = std::min(burst_, tokens_ + static_cast<double>(now_ns - last_ns_) * 1e-9 * rate_hz_);
    last_ns_ = now_ns;
  }
  if (tokens_ < 1.0) return false;
  tokens_ -= 1.0;
  return true;
}

void EventBudget::hold(tunesim::events_t&& ev) {
  for (auto& e : ev.events) {
    if (held_.events.size() >= max_held_) {
      ++dropped_;
      continue;
    }
    stamp_tick(e, ev.tick);
    held_.events.push_back(std::move(e));
  }
  held_.tick = ev.tick;
  held_.sim_time_s = ev.sim_time_s;
  held_.count = static_cast<int32_t>(held_.events.size());
}

std::optional<tunesim::events_t> EventBudget::offer(tunesim::events_t&& ev, int64_t now_ns) {
  if (!take_token(now_ns)) {
    hold(std::move(ev));
    return std::nullopt;
  }
  if (held_.events.empty()) return std::move(ev);
  // Held events first (they are older), then this tick's, within the message's 1024.
  tunesim::events_t out = std::move(held_);
  held_ = tunesim::events_t{};
  for (auto& e : ev.events) {
    if (out.events.size() >= 1024) {
      ++dropped_;
      continue;
    }
    out.events.push_back(std::move(e));
  }
  out.tick = ev.tick;
  out.sim_time_s = ev.sim_time_s;
  out.count = static_cast<int32_t>(out.events.size());
  return out;
}

std::optional<tunesim::events_t> EventBudget::flush(int64_t now_ns) {
  if (held_.events.empty() || !take_token(now_ns)) return std::nullopt;
  tunesim::events_t out = std::move(held_);
  held_ = tunesim::events_t{};
  return out;
}

int64_t EventBudget::take_dropped() {
  const int64_t n = dropped_;
  dropped_ = 0;
  return n;
}

}  // namespace tunesim::app
