#pragma once
// STATUS: the one home of what the daemon reports about itself (status_t) and its JSON
// (GET_STATUS payload). Every field of one report is taken on the sim thread at the end of one
// update, so tick, replay summary, counters and lateness totals describe the same tick. The
// rates and lateness percentiles cover the last closed window (the 1 Hz STATUS period): the
// window is closed by a take with close_window, and its figures are computed off the sim thread.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include <tunesim/status_t.hpp>

#include "sim_server/app/server_stats.hpp"
#include "sim_server/core/sim_loop.hpp"

namespace tunesim::app {

// What the daemon is, fixed at start.
struct StatusIdentity {
  std::string instance, transport, endpoint, build, auth_mode;
  int32_t state_rate_hz = 0;
  int64_t start_ns = 0;  // monotonic ns at start
};

// Parts of a report that live outside the loop, read on the sim thread at the same update.
struct StatusExtras {
  int8_t replay_mode = 0;          // 0 live, 1 recording, 2 replaying
  std::string replay_json = "{}";  // replay system summary (history range, memory, budget)
  int32_t frame_queue_depth = 0;
};

class StatusReporter {
 public:
  explicit StatusReporter(ServerStats& stats) : stats_(stats) {}
  void set_identity(StatusIdentity id);

  // Sim thread, every update: the tick replies of any thread carry, and whether a replay runs
  // (what the bus thread checks before it accepts a retune).
  void note_update(uint64_t tick, int8_t replay_mode) {
    tick_.store(tick, std::memory_order_relaxed);
    replay_mode_.store(replay_mode, std::memory_order_relaxed);
  }
  uint64_t tick() const { return tick_.load(std::memory_order_relaxed); }
  bool replaying() const { return replay_mode_.load(std::memory_order_relaxed) == 2; }

  // Sim thread: a report as of this update. close_window also closes the rate / lateness
  // window (the status thread's 1 Hz take); the window's percentiles follow in wait_window().
  void take(const SimLoop& loop, StatusExtras extras, bool close_window);
  // Number of windows closed so far.
  uint64_t windows_closed() const;
  // Any thread: waits (at most timeout_ms) until window n is closed, computes its lateness
  // percentiles (sorting stays off the sim thread) and returns the latest report, which is
  // that window's when the sim thread got to it in time, else the previous one (never blocks long).
  tunesim::status_t wait_window(uint64_t n, int timeout_ms);
  // The latest report (any thread).
  tunesim::status_t latest() const;

 private:
  ServerStats& stats_;
  std::atomic<uint64_t> tick_{0};
  std::atomic<int8_t> replay_mode_{0};
  mutable std::mutex mutex_;
  std::condition_variable taken_cv_;
  StatusIdentity id_;
  tunesim::status_t latest_;
  uint64_t windows_closed_ = 0;
  // Lateness totals (sim thread only, copied into every report).
  int64_t lateness_samples_total_ = 0;
  int64_t lateness_over_half_ms_total_ = 0;
  std::vector<int64_t> window_lateness_ns_;  // sim thread: samples of the open window
  // The last closed window (under mutex_).
  bool window_pending_ = false;              // closed_lateness_ns_ waits for wait_window()
  std::vector<int64_t> closed_lateness_ns_;
  int64_t window_start_ns_ = 0;
  uint64_t window_start_ticks_ = 0;
  double achieved_rate_hz_ = 0, real_time_factor_ = 0;
  Percentiles lateness_;
};

// A report as the GET_STATUS JSON object (field names as in status_t; reasons as
// "dropped_by_reason", replay_json parsed as "replay").
std::string status_json(const tunesim::status_t& s);

}  // namespace tunesim::app
