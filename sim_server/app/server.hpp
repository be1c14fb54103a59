#pragma once
// The daemon: wires track, tuning, SimLoop, transport and (when built) replay and frames.
// Threads: the bus thread decodes + validates messages and post()s commands to the SimLoop;
// the sim thread runs SimLoop::run() and publishes STATE / EVENTS / acks (TickPublisher);
// the main thread publishes STATUS (1 Hz) and waits for shutdown.
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <tunesim/events_t.hpp>
#include <tunesim/frame_request_t.hpp>
#include <tunesim/input_t.hpp>
#include <tunesim/reply_t.hpp>
#include <tunesim/request_t.hpp>
#include <tunesim/status_t.hpp>

#include "sim_server/app/event_budget.hpp"
#include "sim_server/app/input_admission.hpp"
#include "sim_server/app/reply_cache.hpp"
#include "sim_server/app/server_options.hpp"
#include "sim_server/app/server_stats.hpp"
#include "sim_server/app/tuning_service.hpp"
#include "sim_server/core/clock.hpp"
#include "sim_server/core/sim_loop.hpp"
#include "sim_server/transport/auth.hpp"
#include "sim_server/transport/bus.hpp"

namespace tunesim::app {

struct ReplayBridge;  // replay_requests.cpp
struct FrameBridge;   // frame_requests.cpp
struct ManoeuvreBridge;  // manoeuvre_requests.cpp

class Server final : public TickPublisher {
 public:
  explicit Server(ServerOptions options);
  ~Server() override;
  // Loads track and tuning, creates the world, the bus and the subscriptions. Empty on success.
  std::string init();
  // Starts the bus and sim threads.
  std::string start();
  // Main thread: publishes STATUS at 1 Hz until stop is set (checked every 20 ms).
  void run_status_loop(const std::atomic<bool>& stop);
  // Stops the sim thread, then the bus; returns within ~200 ms.
  void shutdown();

  // TickPublisher (sim thread)
  void on_tick(const SimLoop& loop, const TickInputs& applied, const TickReport& report) override;
  void on_update(const SimLoop& loop) override;

  // --- shared with replay_requests.cpp / frame_requests.cpp ---
  const ServerOptions& options() const { return options_; }
  SimLoop& loop() { return *loop_; }
  transport::Bus& bus() { return *bus_; }
  ServerStats& stats() { return stats_; }
  std::string channel(const char* name) const;
  // Replies (any thread): publishes, caches, counts.
  void reply(const tunesim::request_t& r, bool ok, const std::string& error, int64_t tick, const std::string& payload);
  void reply_error(const tunesim::request_t& r, const std::string& error);
  void reply_ok(const tunesim::request_t& r, int64_t tick, const std::string& payload = "{}");
  // Sim thread: fn(tick that applies what was posted so far): after the next tick, or at the
  // end of this update with tick + 1 when the loop is then paused with no steps pending.
  void when_applied(SimLoop& loop, std::function<void(uint64_t)> fn);
  void answer_awaiting(uint64_t tick);
  // Sim thread: fn at the end of this update (after its tick, if one was due).
  void at_end_of_update(std::function<void(const SimLoop&)> fn) { end_of_update_.push_back(std::move(fn)); }
  void request_state_publish() { force_state_ = true; }   // sim thread
  void publish_sim_event(int16_t kind, const char* name, double value, const std::string& text);  // sim thread
  void publish_events(tunesim::events_t&& ev);  // sim thread, within the EVENTS budget

 private:
  void on_input_bytes(const transport::ReceivedMessage& m);
  void on_request_bytes(const transport::ReceivedMessage& m);
  void on_frame_request_bytes(const transport::ReceivedMessage& m);
  void handle_request(const tunesim::request_t& r);        // requests.cpp
  void handle_tuning_request(const tunesim::request_t& r); // requests.cpp
  void handle_step(const tunesim::request_t& r);           // requests.cpp
  void publish_state(const SimLoop& loop);
  void publish_tuning();
  tunesim::status_t collect_status(bool take_window);
  void publish_ack(const std::string& client_id, int64_t seq, bool ok, int64_t tick, const std::string& error);
  // admitted_inputs.cpp: after decode + validation + authentication
  void init_admission();
  void admit_input(tunesim::input_t&& in, int64_t receive_ns);         // bus thread
  void drain_admitted_inputs(SimLoop& loop);                           // sim thread
  void apply_input(SimLoop& loop, const tunesim::input_t& in);         // sim thread
  bool admit_request(const transport::ReceivedMessage& m, const tunesim::request_t& r);  // false: answered busy / dropped
  void reply_busy(const tunesim::request_t& r, const std::string& why);

  ServerOptions options_;
  int state_every_ = 10;
  int64_t start_ns_ = 0;
  std::unique_ptr<Track> track_;
  std::string track_text_;
  TuningService tuning_;
  SteadyClock clock_;
  std::unique_ptr<SimLoop> loop_;
  std::unique_ptr<transport::Bus> bus_;
  ReplyCache replies_;
  ServerStats stats_;
  std::shared_ptr<ReplayBridge> replay_;  // shared_ptr: deletable where the type is incomplete
  std::shared_ptr<FrameBridge> frames_;
  std::shared_ptr<ManoeuvreBridge> manoeuvres_;  // manoeuvre_requests.cpp: RUN_MANOEUVRE's worker
  void init_manoeuvres();
  void handle_manoeuvre_request(const tunesim::request_t& r);  // copy the world on the sim thread, run on the worker
  void stop_manoeuvres();  // after the sim thread stopped: cancels the run under way
  // replay_requests.cpp / frame_requests.cpp
  std::string init_replay();
  std::string init_frames();
  void stop_frames();
  bool handle_replay_request(const tunesim::request_t& r);  // true when r is a replay kind
  void handle_frame_request(const tunesim::frame_request_t& r);
  int8_t replay_mode_on_sim_thread() const;
  // Posts a command that copies the replay summary into replay_json_ (STATUS, 1 s late).
  void refresh_replay_json();
  void stop_replay();  // after the sim thread stopped: flush the journal
  void handle_save(const tunesim::request_t& r);  // name check here, serialize on the sim thread, write on the file worker
  void handle_load(const tunesim::request_t& r);  // read + parse + check on the file worker, adopt on the sim thread
  // Sim thread: the world's physics become what GET_TUNING / TUNING report when they differ.
  void sync_tuning_in_force(const SimLoop& loop, const std::string& source);
  // Sim thread: the ticks recorded so far go to the journal file before their inputs are acked.
  void sync_journal_before_acks();
  int32_t frame_queue_depth() const;

  // transport thread only
  std::map<std::string, int64_t> last_input_seq_;
  // admitted_inputs.cpp
  std::unique_ptr<InputAdmission> admission_;
  std::unique_ptr<ClientBuckets> request_buckets_;
  std::unique_ptr<ClientBuckets> busy_reply_buckets_;
  std::atomic<bool> drain_posted_{false};
  std::vector<InputAdmission::Item> admitted_;  // sim thread scratch

  // Authentication (server_auth.cpp): key loaded by init_auth(); null with --insecure.
  std::string init_auth();
  // True when m carries a valid tag and a fresh counter for (kind, client_id), or --insecure;
  // else counts the reason, logs at most once per sender per second, and returns false.
  bool authentic(const transport::ReceivedMessage& m, const char* kind, const std::string& client_id);
  std::unique_ptr<transport::MessageAuth> auth_;
  transport::ReplayWindow replay_window_;
  transport::PerKeyRateLimit auth_log_limit_;

  // sim thread only
  struct PendingStep {
    tunesim::request_t request;
    uint64_t count = 0;
    bool anchored = false;   // from / target are set at the end of the update that queued it
    uint64_t from_tick = 0;
    uint64_t target_tick = 0;
  };
  std::vector<PendingStep> pending_steps_;
  // Run at the end of the current update, after its tick (if any): replies that must report
  // the tick the loop actually stopped at (a tick already due runs after the command).
  std::vector<std::function<void(const SimLoop&)>> end_of_update_;
  std::vector<std::function<void(uint64_t)>> awaiting_tick_;  // sim thread: answered by the next tick
  bool tick_callback_armed_ = false;                          // sim thread
  bool end_callback_armed_ = false;                           // sim thread
  bool force_state_ = true;
  EventBudget event_budget_;  // sim thread
  uint64_t last_state_tick_ = UINT64_MAX;

  // sim -> status thread
  struct SimSummary {
    uint64_t tick = 0;
    double tick_dt_s = 0.001;
    bool paused = false;
    int8_t run_mode = 0;
    double speed_factor = 1.0;
    int8_t replay_mode = 0;
    uint64_t ticks_total = 0;
    uint64_t deadline_resets = 0;
    int32_t command_queue_depth = 0;
  };
  mutable std::mutex summary_mutex_;
  SimSummary summary_;
  std::string replay_json_ = "{}";  // under summary_mutex_

  std::atomic<bool> sim_stop_{false};
  std::thread sim_thread_;
  bool started_ = false;
  // status rate window
  int64_t window_start_ns_ = 0;
  uint64_t window_start_ticks_ = 0;
  double achieved_rate_hz_ = 0;
  double real_time_factor_ = 0;
  Percentiles last_lateness_;
  int64_t lateness_samples_total_ = 0;      // since start
  int64_t lateness_over_half_ms_total_ = 0;  // samples later than 0.5 ms, since start
  std::mutex status_mutex_;
};

// status_t as a JSON object (GET_STATUS payload).
std::string status_json(const tunesim::status_t& s);

}  // namespace tunesim::app
