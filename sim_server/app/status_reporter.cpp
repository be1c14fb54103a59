#include "sim_server/app/status_reporter.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>

#include "sim_server/transport/bus.hpp"

// The JSON field list of status_t, in message order. nlohmann's NLOHMANN_DEFINE_TYPE_* macros
// of this release write only nlohmann::json (keys sorted); the same field expansion into an
// ordered_json keeps the order of the schema, which `tunesim status` prints.
namespace tunesim {
inline void to_json(nlohmann::ordered_json& nlohmann_json_j, const status_t& nlohmann_json_t) {
  NLOHMANN_JSON_EXPAND(NLOHMANN_JSON_PASTE(
      NLOHMANN_JSON_TO, instance, transport, endpoint, build, uptime_s, tick, sim_time_s, tick_dt_s, paused, run_mode,
      speed_factor, state_rate_hz, achieved_tick_rate_hz, real_time_factor, tick_lateness_p50_ms, tick_lateness_p99_ms,
      tick_lateness_max_ms, tick_lateness_samples, tick_lateness_over_0_5ms, deadline_resets, command_queue_depth,
      frame_queue_depth, messages_received, inputs_applied, requests_handled, requests_repeated, malformed_messages,
      rejected_messages, dropped_messages, clients_seen, client_ids, replay_mode, recording, replaying, auth_mode))
}
}  // namespace tunesim

namespace tunesim::app {

namespace {
constexpr size_t kMaxWindowSamples = 1u << 20;  // a window that is never closed stays bounded
constexpr int64_t kOverHalfMsNs = 500000;
}  // namespace

void StatusReporter::set_identity(StatusIdentity id) {
  std::lock_guard<std::mutex> lock(mutex_);
  id_ = std::move(id);
  latest_.instance = id_.instance;  // what STATUS says before the first take
  latest_.transport = id_.transport;
  latest_.endpoint = id_.endpoint;
  latest_.build = id_.build;
  latest_.auth_mode = id_.auth_mode;
  latest_.state_rate_hz = id_.state_rate_hz;
  latest_.replay_json = "{}";
  window_start_ns_ = transport::monotonic_ns();
  window_start_ticks_ = 0;
}

void StatusReporter::take(const SimLoop& loop, StatusExtras extras, bool close_window) {
  const int64_t now = transport::monotonic_ns();
  std::vector<int64_t> fresh = stats_.take_lateness();
  lateness_samples_total_ += static_cast<int64_t>(fresh.size());
  lateness_over_half_ms_total_ += std::count_if(fresh.begin(), fresh.end(), [](int64_t ns) { return ns > kOverHalfMsNs; });
  if (window_lateness_ns_.size() + fresh.size() <= kMaxWindowSamples)
    window_lateness_ns_.insert(window_lateness_ns_.end(), fresh.begin(), fresh.end());

  const World& w = loop.world();
  tunesim::status_t s;
  s.tick = static_cast<int64_t>(w.tick);
  s.tick_dt_s = w.params.tick_dt_s;
  s.sim_time_s = static_cast<double>(w.tick) * w.params.tick_dt_s;
  s.paused = loop.paused();
  s.run_mode = static_cast<int8_t>(loop.run_mode());
  s.speed_factor = loop.speed_factor();
  s.tick_lateness_samples = lateness_samples_total_;
  s.tick_lateness_over_0_5ms = lateness_over_half_ms_total_;
  s.deadline_resets = static_cast<int64_t>(loop.stats().deadline_resets);
  s.command_queue_depth = static_cast<int32_t>(loop.queue_depth());
  s.frame_queue_depth = extras.frame_queue_depth;
  s.messages_received = stats_.messages_received;
  s.inputs_applied = stats_.inputs_applied;
  s.requests_handled = stats_.requests_handled;
  s.requests_repeated = stats_.requests_repeated;
  s.malformed_messages = stats_.malformed;
  s.rejected_messages = stats_.rejected;
  s.dropped_messages = stats_.dropped;
  for (const auto& [reason, count] : stats_.reasons.snapshot()) {
    s.reasons.push_back(reason);
    s.reason_counts.push_back(count);
  }
  s.reason_count = static_cast<int32_t>(s.reasons.size());
  s.clients_seen = stats_.clients_seen();
  s.client_ids = stats_.recent_clients();
  s.client_count = static_cast<int32_t>(s.client_ids.size());
  s.replay_mode = extras.replay_mode;
  s.recording = extras.replay_mode == 1;
  s.replaying = extras.replay_mode == 2;
  s.replay_json = extras.replay_json.empty() ? "{}" : std::move(extras.replay_json);

  std::lock_guard<std::mutex> lock(mutex_);
  s.instance = id_.instance;
  s.transport = id_.transport;
  s.endpoint = id_.endpoint;
  s.build = id_.build;
  s.auth_mode = id_.auth_mode;
  s.state_rate_hz = id_.state_rate_hz;
  s.uptime_s = static_cast<double>(now - id_.start_ns) / 1e9;
  if (close_window) {
    closed_lateness_ns_.swap(window_lateness_ns_);
    window_lateness_ns_.clear();
    const double wall_s = static_cast<double>(now - window_start_ns_) / 1e9;
    const uint64_t ticks_total = loop.stats().ticks;
    if (wall_s > 0) {
      const double ticks = static_cast<double>(ticks_total - window_start_ticks_);
      achieved_rate_hz_ = ticks / wall_s;
      real_time_factor_ = ticks * w.params.tick_dt_s / wall_s;
    }
    window_start_ns_ = now;
    window_start_ticks_ = ticks_total;
    window_pending_ = true;
    ++windows_closed_;
  }
  s.achieved_tick_rate_hz = achieved_rate_hz_;
  s.real_time_factor = real_time_factor_;
  s.tick_lateness_p50_ms = lateness_.p50_ms;
  s.tick_lateness_p99_ms = lateness_.p99_ms;
  s.tick_lateness_max_ms = lateness_.max_ms;
  latest_ = std::move(s);
  taken_cv_.notify_all();
}

uint64_t StatusReporter::windows_closed() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return windows_closed_;
}

tunesim::status_t StatusReporter::wait_window(uint64_t n, int timeout_ms) {
  std::unique_lock<std::mutex> lock(mutex_);
  taken_cv_.wait_for(lock, std::chrono::milliseconds(timeout_ms), [&] { return windows_closed_ >= n; });
  if (window_pending_) {
    // Sorted off the sim thread, outside the lock: take() never waits for it.
    std::vector<int64_t> samples;
    samples.swap(closed_lateness_ns_);
    window_pending_ = false;
    lock.unlock();
    const Percentiles p = percentiles_ms(samples);
    lock.lock();
    lateness_ = p;
    latest_.tick_lateness_p50_ms = p.p50_ms;
    latest_.tick_lateness_p99_ms = p.p99_ms;
    latest_.tick_lateness_max_ms = p.max_ms;
  }
  return latest_;
}

tunesim::status_t StatusReporter::latest() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return latest_;
}

std::string status_json(const tunesim::status_t& s) {
  nlohmann::ordered_json j = s;
  nlohmann::ordered_json reasons = nlohmann::ordered_json::object();
  for (int32_t i = 0; i < s.reason_count; ++i) reasons[s.reasons[i]] = s.reason_counts[i];
  // The order of the earlier hand-written object: counters, reasons, clients, replay, auth.
  nlohmann::ordered_json out;
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (it.key() == "clients_seen") out["dropped_by_reason"] = reasons;
    if (it.key() == "auth_mode") out["replay"] = nlohmann::ordered_json::parse(s.replay_json, nullptr, false);
    out[it.key()] = it.value();
  }
  return out.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace tunesim::app
