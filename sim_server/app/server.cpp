#include "sim_server/app/server.hpp"

#include <pthread.h>
#include <sched.h>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include <tunesim/events_t.hpp>
#include <tunesim/input_ack_t.hpp>
#include <tunesim/state_t.hpp>
#include <tunesim/tuning_t.hpp>

#include "msgs/channels.hpp"
#include "sim_server/app/log.hpp"
#include "server_build_info.hpp"
#include "sim_server/app/message_validation.hpp"
#include "sim_server/app/state_message.hpp"
#include "sim_server/app/thread_slice.hpp"
#include "sim_server/config/track_file.hpp"
#include "sim_server/core/world_step.hpp"
#include "sim_server/transport/bus_factory.hpp"
#include "sim_server/transport/lcm_codec.hpp"


namespace tunesim::app {

namespace {
constexpr int kInputTransportQueue = 1024;     // ~2 ms of bus-thread work: older arrivals are dropped
constexpr int kRequestTransportQueue = 256;

RunMode run_mode_from(const std::string& s) { return run_mode_from_string(s).value_or(RunMode::RealTime); }
}  // namespace

Server::Server(ServerOptions options) : options_(std::move(options)) {}

Server::~Server() { shutdown(); }

std::string Server::channel(std::string_view name) const { return channels::name(options_.instance, name); }

Result<void> Server::init() {
  if (auto errors = validate_server_options(options_); !errors.empty()) {
    if (errors.size() == 1) return errors.front();
    std::string s;
    for (auto& e : errors) s += (s.empty() ? "" : "\n") + e.message;
    return error(s);
  }
  LogLevel level = LogLevel::Info;
  parse_log_level(options_.log_level, level);
  set_log_level(level);
  state_every_ = state_every_ticks(options_);
  start_ns_ = transport::monotonic_ns();

  {
    std::ifstream f(options_.track_path);
    if (!f)
      return Error{"track = '" + options_.track_path + "': cannot open the file", "track", options_.track_path,
                   "a readable track file"};
    std::ostringstream text;
    text << f.rdbuf();
    track_text_ = text.str();
  }
  auto track = load_track_file(options_.track_path);
  if (auto* e = track.if_error()) return *e;
  track_ = std::make_unique<Track>(std::move(*track));

  if (auto r = tuning_.load_initial(options_.tuning_path, options_.tuning_path_given, options_.dt_s); !r) return r;

  World world = make_world(*track_, tuning_.initial_physics());
  loop_ = std::make_unique<SimLoop>(std::move(world), *track_, clock_);
  init_intake();
  loop_->add_publisher(this);
  loop_->set_run_mode(run_mode_from(options_.mode), options_.factor);
  if (options_.start_paused) loop_->pause();

  if (auto r = init_auth(); !r) return r;
  // LCM: the control channels on a batched reader that rate-limits each sender before decode.
  options_.transport.lcm_batched_channels = {channel("INPUT"), channel("REQUEST"), channel("FRAME_REQUEST")};
  options_.transport.on_transport_drop = [this](const std::string& reason, int64_t n) {
    if (reason.rfind("malformed.", 0) != 0) return stats_.drop(reason, n);
    add_saturating(stats_.malformed, n);
    stats_.reasons.add(reason, n);
  };
  auto bus = transport::make_bus(options_.transport);
  if (auto* e = bus.if_error()) return *e;
  bus_ = std::move(*bus);

  if (auto r = init_replay(); !r) return r;
  if (auto e = init_frames(); !e.empty()) log_warn("frames disabled: " + e);
  init_manoeuvres();

  auto ok = [](int id) { return id >= 0; };
  Intake& intake = *intake_;
  const int input_sub =
      bus_->subscribe(channel(channels::kInput), [&intake](const transport::ReceivedMessage& m) { intake.on_input(m); });
  const int request_sub =
      bus_->subscribe(channel(channels::kRequest), [&intake](const transport::ReceivedMessage& m) { intake.on_request(m); });
  if (!ok(input_sub) || !ok(request_sub) ||
      !ok(bus_->subscribe(channel(channels::kFrameRequest),
                          [&intake](const transport::ReceivedMessage& m) { intake.on_frame_request(m); })))
    return error("transport: cannot subscribe to the server's channels");
  // What waits in the transport for the bus thread is bounded in count (so in age) per channel.
  bus_->set_queue_capacity(input_sub, kInputTransportQueue);
  bus_->set_queue_capacity(request_sub, kRequestTransportQueue);
  StatusIdentity id;
  id.instance = options_.instance;
  id.transport = bus_->kind();
  id.endpoint = bus_->endpoint();
  id.build = TUNESIM_BUILD_FINGERPRINT_TEXT;
  id.auth_mode = intake_->authenticated() ? "hmac-sha256" : "insecure";
  id.state_rate_hz = static_cast<int32_t>(std::lround(1.0 / (loop_->world().params.tick_dt_s * state_every_)));
  id.start_ns = start_ns_;
  status_.set_identity(std::move(id));
  status_.note_update(loop_->world().tick, replay_mode_on_sim_thread());
  take_status(*loop_, false);  // the sim thread does not run yet
  return {};
}

Result<void> Server::start() {
  if (auto e = bus_->start(); !e) return e;
  publish_tuning();
  sim_stop_ = false;
  sim_thread_ = std::thread([this] {
    pthread_setname_np(pthread_self(), "tunesim-sim");  // for top -H and benchmarks
    if (options_.rt_priority == 0 && options_.sim_slice_us > 0)
      if (auto sliced = set_this_thread_slice_ns(int64_t{options_.sim_slice_us} * 1000); !sliced)
        log_warn("sim-slice-us = " + std::to_string(options_.sim_slice_us) + " not applied: " + sliced.error().message);
    loop_->run(sim_stop_);
  });
  if (options_.rt_priority > 0) {
    sched_param sp{};
    sp.sched_priority = options_.rt_priority;
    if (const int rc = pthread_setschedparam(sim_thread_.native_handle(), SCHED_FIFO, &sp); rc != 0)
      log_warn("rt-priority = " + std::to_string(options_.rt_priority) + " not applied (" + std::strerror(rc) +
               "; needs CAP_SYS_NICE): the sim thread runs with normal scheduling");
  }
  started_ = true;
  log_info("started: instance '" + options_.instance + "' on " + bus_->kind() + " " + bus_->endpoint() + ", dt " +
           nlohmann::json(options_.dt_s).dump() + " s, mode " + options_.mode + ", STATE every " +
           std::to_string(state_every_) + " ticks, track " + options_.track_path);
  return {};
}

void Server::shutdown() {
  if (!started_) return;
  started_ = false;
  sim_stop_ = true;
  if (sim_thread_.joinable()) sim_thread_.join();
  stop_replay();
  stop_frames();
  stop_manoeuvres();
  if (bus_) bus_->stop();
  log_info("stopped at tick " + std::to_string(loop_->world().tick));
}

// ---------------------------------------------------------------- replies and acks

void Server::reply(const tunesim::request_t& r, bool ok, const std::string& error, int64_t tick,
                   const std::string& payload) {
  const tunesim::reply_t rep = make_reply(r, ok, error, tick, payload);
  replies_.complete(rep);
  ++stats_.requests_handled;
  if (!ok) log_debug("request " + std::to_string(r.request_id) + " from '" + r.client_id + "' failed: " + error);
  publish(channels::kReply, rep);
}

void Server::reply_error(const tunesim::request_t& r, const std::string& error) {
  reply(r, false, error, static_cast<int64_t>(status_.tick()), "{}");
}

void Server::publish_failed(std::string_view name, const std::string& e) {
  stats_.drop("publish_failed." + std::string(name));
  // Logging is not simulation state: the monotonic clock only paces the warnings.
  static std::atomic<int64_t> last_log_ns{INT64_MIN / 2};
  const int64_t now_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                             std::chrono::steady_clock::now().time_since_epoch()).count();
  int64_t last = last_log_ns.load();
  if (now_ns - last >= 1000000000 && last_log_ns.compare_exchange_strong(last, now_ns))
    log_warn(e + " (publish failures are counted in STATUS as publish_failed.<CHANNEL>)");
}

void Server::reply_ok(const tunesim::request_t& r, int64_t tick, const std::string& payload) {
  reply(r, true, "", tick, payload);
}

void Server::publish_ack(const std::string& client_id, int64_t seq, bool ok, int64_t tick, const std::string& error) {
  tunesim::input_ack_t ack;
  ack.client_id = client_id;
  ack.seq = seq;
  ack.ok = ok;
  ack.applied_tick = tick;
  ack.error = error;
  publish(channels::kInputAck, ack);
}

void Server::when_applied(SimLoop& loop, std::function<void(uint64_t)> fn) {
  // One list for everything the next tick applies, answered by that tick, or while paused at
  // the end of this update (with tick + 1): at most one callback of each kind is armed, so a
  // long pause with inputs streaming in holds nothing but this list. With an open journal an
  // input is acknowledged only once in it, so while paused its ack waits for the tick (STEP or
  // PLAY) that applies and journals it: an ack promises what kill -9 cannot take back.
  awaiting_tick_.push_back(std::move(fn));
  if (!tick_callback_armed_) {
    tick_callback_armed_ = true;
    loop.after_next_tick([this](uint64_t tick) {
      tick_callback_armed_ = false;
      sync_journal_before_acks();  // acknowledged = in the journal file (--journal)
      answer_awaiting(tick);
    });
  }
  if (!end_callback_armed_) {
    end_callback_armed_ = true;
    at_end_of_update([this](const SimLoop& l) {
      end_callback_armed_ = false;
      if (l.paused() && l.steps_pending() == 0 && !journal_open()) answer_awaiting(l.world().tick + 1);
    });
  }
}

void Server::answer_awaiting(uint64_t tick) {
  std::vector<std::function<void(uint64_t)>> ready;
  ready.swap(awaiting_tick_);
  for (auto& f : ready) f(tick);
}

// ---------------------------------------------------------------- sim thread publishing

void Server::publish_state(const SimLoop& loop) {
  tunesim::state_t s;
  StateExtras extras;
  extras.replay_mode = replay_mode_on_sim_thread();
  extras.tuning_revision = tuning_.applied_revision();
  fill_state(loop, extras, s);
  publish(channels::kState, s);
  last_state_tick_ = loop.world().tick;
  force_state_ = false;
}

void Server::publish_sim_event(int16_t kind, const char* name, double value, const std::string& text) {
  tunesim::events_t ev;
  ev.tick = static_cast<int64_t>(loop_->world().tick);
  ev.sim_time_s = static_cast<double>(loop_->world().tick) * loop_->world().params.tick_dt_s;
  tunesim::event_t e;
  e.kind = kind;
  e.name = name;
  e.wheel = -1;
  e.value = value;
  e.text = text;
  ev.events.push_back(e);
  ev.count = 1;
  publish_events(std::move(ev));
}

void Server::publish_events(tunesim::events_t&& ev) {
  // At most 100 EVENTS messages per second, whatever the car or a client does (event_budget.hpp).
  auto out = event_budget_.offer(std::move(ev), transport::monotonic_ns());
  if (auto n = event_budget_.take_dropped(); n > 0) stats_.drop("events_over_budget", n);
  if (!out) return;
  publish(channels::kEvents, *out);
}

void Server::on_tick(const SimLoop& loop, const TickInputs& applied, const TickReport& report) {
  const World& w = loop.world();
  if (!loop.paused() && loop.run_mode() != RunMode::AsFastAsPossible)
    stats_.add_lateness_ns(loop.stats().last_lateness_ns);
  if (!report.events.empty()) {
    tunesim::events_t ev;
    fill_events(w, report, ev);
    publish_events(std::move(ev));
  }
  if (applied.tuning && replay_mode_on_sim_thread() == 2)  // a replayed retune is what GET_TUNING reports
    sync_tuning_in_force(loop, "replayed retune at tick " + std::to_string(w.tick));
  bool reset = false;
  for (InputEvent e : applied.events) reset = reset || e == InputEvent::ResetCar;
  const bool last_step = loop.paused() && loop.steps_pending() == 0;
  if (w.tick % static_cast<uint64_t>(state_every_) == 0 || force_state_ || reset || last_step || applied.tuning)
    publish_state(loop);
}

void Server::on_update(const SimLoop& loop) {
  const uint64_t tick = loop.world().tick;
  if (!end_of_update_.empty()) {
    std::vector<std::function<void(const SimLoop&)>> fns;
    fns.swap(end_of_update_);
    for (auto& fn : fns) fn(loop);
  }
  answer_finished_steps(loop);
  if (force_state_) publish_state(loop);
  if (event_budget_.held() > 0)
    if (auto held = event_budget_.flush(transport::monotonic_ns()))
      publish(channels::kEvents, *held);
  status_.note_update(tick, replay_mode_on_sim_thread());
}

void Server::publish_tuning() {
  publish(channels::kTuning, tuning_.message());
}

// ---------------------------------------------------------------- STATUS

void Server::take_status(const SimLoop& loop, bool close_window) {
  StatusExtras extras;
  extras.replay_mode = replay_mode_on_sim_thread();
  extras.replay_json = replay_summary_json();
  extras.frame_queue_depth = frame_queue_depth();
  status_.take(loop, std::move(extras), close_window);
}

tunesim::status_t Server::collect_status() {
  const uint64_t n = status_.windows_closed() + 1;
  loop_->post([this](SimLoop& loop) {
    take_status(loop, true);
    // No tick, no STATE: once a second a paused server repeats it, so a client that starts
    // watching after the last change (a revert, a step) still sees the state it is paused at.
    if (loop.paused() && loop.steps_pending() == 0) request_state_publish();
  });
  // A sim thread that does not get to it within 250 ms (a long LOAD adoption) leaves this
  // period's STATUS at the previous report: the status thread never waits longer.
  return status_.wait_window(n, 250);
}

void Server::run_status_loop(const std::atomic<bool>& stop) {
  int64_t next = transport::monotonic_ns() + 1000000000LL;
  while (!stop.load()) {
    const int64_t now = transport::monotonic_ns();
    if (now >= next) {
      next += 1000000000LL;
      if (now > next) next = now + 1000000000LL;
      publish(channels::kStatus, collect_status());
      if (bus_->kind() == "lcm") publish_tuning();  // LCM has no late-joiner durability
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace tunesim::app
