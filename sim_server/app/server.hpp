#pragma once
// The daemon: wires track, tuning, SimLoop, transport and (when built) replay and frames.
// Threads: the bus thread decodes + validates messages and post()s commands to the SimLoop;
// the sim thread runs SimLoop::run() and publishes STATE / EVENTS / acks (TickPublisher);
// the main thread publishes STATUS (1 Hz; taken on the sim thread, StatusReporter) and waits for
// shutdown. Request handling by kind: requests.cpp (clock, car, tuning, status), replay_requests.cpp,
// frame_requests.cpp, manoeuvre_requests.cpp; intake (decode, validate, authenticate, admit):
// intake.cpp; admitted inputs on the sim thread: admitted_inputs.cpp; the key: server_auth.cpp.
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <tunesim/events_t.hpp>
#include <tunesim/frame_request_t.hpp>
#include <tunesim/input_t.hpp>
#include <tunesim/reply_t.hpp>
#include <tunesim/request_t.hpp>
#include <tunesim/status_t.hpp>

#include "msgs/channels.hpp"
#include "sim_server/app/event_budget.hpp"
#include "sim_server/app/input_admission.hpp"
#include "sim_server/app/intake.hpp"
#include "sim_server/app/reply_cache.hpp"
#include "sim_server/app/server_options.hpp"
#include "sim_server/app/server_stats.hpp"
#include "sim_server/app/status_reporter.hpp"
#include "sim_server/app/tuning_service.hpp"
#include "sim_server/core/clock.hpp"
#include "sim_server/core/sim_loop.hpp"
#include "sim_server/transport/auth.hpp"
#include "sim_server/transport/bus.hpp"
#include "sim_server/transport/lcm_codec.hpp"

namespace tunesim::app {

// The answer to an INPUT or retune that arrives while a replay drives the sim (not applied).
inline constexpr const char* kNotAppliedWhileReplaying =
    "not applied: the server is replaying recorded inputs, which override live inputs and retunes; "
    "take over first with `tunesim takeover` (then the simulation continues live from the current tick)";

struct ReplayBridge;  // replay_requests.cpp
struct FrameBridge;   // frame_requests.cpp
struct ManoeuvreBridge;  // manoeuvre_requests.cpp

class Server final : public TickPublisher {
 public:
  explicit Server(ServerOptions options);
  ~Server() override;
  // Loads track and tuning, creates the world, the bus and the subscriptions.
  Result<void> init();
  // Starts the bus and sim threads.
  Result<void> start();
  // Main thread: publishes STATUS at 1 Hz until stop is set (checked every 20 ms).
  void run_status_loop(const std::atomic<bool>& stop);
  // Stops the sim thread, flushes the journal, stops the renderer (waits at most 200 ms for
  // it), the manoeuvre worker and the bus; returns within ~300 ms.
  void shutdown();
  // True when the OSMesa renderer was started (main ends the process without exit handlers).
  bool renderer_started() const;

  // TickPublisher (sim thread)
  void on_tick(const SimLoop& loop, const TickInputs& applied, const TickReport& report) override;
  void on_update(const SimLoop& loop) override;

  // --- shared with replay_requests.cpp / frame_requests.cpp ---
  const ServerOptions& options() const { return options_; }
  SimLoop& loop() { return *loop_; }
  transport::Bus& bus() { return *bus_; }
  ServerStats& stats() { return stats_; }
  // "TUNESIM/<instance>/<name>"; name is one of msgs/channels.hpp's constants.
  std::string channel(std::string_view name) const;
  // Publishes msg on this instance's channel `name` (any thread); a failure is logged, never fatal.
  template <typename Msg>
  void publish(std::string_view name, const Msg& msg) {
    if (auto r = transport::publish_message(*bus_, channel(name), msg); !r) publish_failed(name, r.error().message);
  }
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
  void handle_request(const tunesim::request_t& r);        // requests.cpp
  void handle_tuning_request(const tunesim::request_t& r); // requests.cpp
  void handle_step(const tunesim::request_t& r);           // requests.cpp
  void answer_finished_steps(const SimLoop& loop);         // requests.cpp, end of every update
  void publish_state(const SimLoop& loop);
  void publish_tuning();
  // A message not sent (e.g. a DDS writer's history full): counted as publish_failed.NAME,
  // logged at most once per second.
  void publish_failed(std::string_view name, const std::string& e);
  // Sim thread: a STATUS report as of this update (StatusReporter::take).
  void take_status(const SimLoop& loop, bool close_window);
  // Status thread: closes the 1 Hz window on the sim thread and returns its report.
  tunesim::status_t collect_status();
  // Sim thread: an INPUT or retune that a replay would override is refused with the hint to take over.
  void refuse_while_replaying(const tunesim::request_t& r);
  bool replaying_now() const { return status_.replaying(); }
  void publish_ack(const std::string& client_id, int64_t seq, bool ok, int64_t tick, const std::string& error);
  // admitted_inputs.cpp: the intake's outlet, and its admitted inputs on the sim thread
  void init_intake();
  void post_drain();                                                   // bus thread
  void drain_admitted_inputs(SimLoop& loop);                           // sim thread
  void apply_input(SimLoop& loop, const tunesim::input_t& in);         // sim thread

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
  Result<void> init_replay();
  std::string init_frames();
  void stop_frames();
  bool handle_replay_request(const tunesim::request_t& r);  // true when r is a replay kind
  void handle_frame_request(const tunesim::frame_request_t& r);
  int8_t replay_mode_on_sim_thread() const;
  void note_replay_mode(SimLoop& loop);  // sim thread: publish the replay mode to the bus threads now
  // Sim thread: the replay summary JSON that STATUS carries (history range, memory, budget).
  std::string replay_summary_json() const;
  void stop_replay();  // after the sim thread stopped: flush the journal
  void handle_save(const tunesim::request_t& r);  // name check here, serialize on the sim thread, write on the file worker
  void handle_load(const tunesim::request_t& r);  // read + parse + check on the file worker, adopt on the sim thread
  // Sim thread: the world's physics become what GET_TUNING / TUNING report when they differ.
  void sync_tuning_in_force(const SimLoop& loop, const std::string& source);
  // Sim thread: the ticks recorded so far go to the journal file before their inputs are acked.
  void sync_journal_before_acks();
  // Sim thread: a --journal file is open, so an ack waits for the tick that journals its input.
  bool journal_open() const;
  int32_t frame_queue_depth() const;

  // INPUT / REQUEST / FRAME_REQUEST from the bus thread (intake.hpp); admitted_inputs.cpp
  std::unique_ptr<Intake> intake_;
  std::atomic<bool> drain_posted_{false};
  std::vector<InputAdmission::Item> admitted_;  // sim thread scratch

  // Authentication (server_auth.cpp): loads or creates the key and gives it to the intake
  // (none with --insecure).
  Result<void> init_auth();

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

  StatusReporter status_{stats_};  // STATUS reports, taken on the sim thread

  std::atomic<bool> sim_stop_{false};
  std::thread sim_thread_;
  bool started_ = false;
};

}  // namespace tunesim::app
