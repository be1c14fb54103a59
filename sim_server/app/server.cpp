#include "sim_server/app/server.hpp"

#include <pthread.h>
#include <sched.h>
#include <algorithm>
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
#include "sim_server/config/track_file.hpp"
#include "sim_server/core/world_step.hpp"
#include "sim_server/transport/bus_factory.hpp"
#include "sim_server/transport/lcm_codec.hpp"


namespace tunesim::app {

namespace {
constexpr size_t kMaxTrackedClients = 100000;  // input sequence state kept per client id
constexpr int kInputTransportQueue = 1024;     // ~2 ms of bus-thread work: older arrivals are dropped
constexpr int kRequestTransportQueue = 256;

RunMode run_mode_from(const std::string& s) { return run_mode_from_string(s).value_or(RunMode::RealTime); }
}  // namespace

Server::Server(ServerOptions options) : options_(std::move(options)) {}

Server::~Server() { shutdown(); }

std::string Server::channel(const char* name) const { return channels::name(options_.instance, name); }

std::string Server::init() {
  if (auto errors = validate_server_options(options_); !errors.empty()) {
    std::string s;
    for (auto& e : errors) s += (s.empty() ? "" : "\n") + e;
    return s;
  }
  LogLevel level = LogLevel::Info;
  parse_log_level(options_.log_level, level);
  set_log_level(level);
  state_every_ = state_every_ticks(options_);
  start_ns_ = transport::monotonic_ns();

  {
    std::ifstream f(options_.track_path);
    if (!f) return "track = '" + options_.track_path + "': cannot open the file";
    std::ostringstream text;
    text << f.rdbuf();
    track_text_ = text.str();
  }
  auto track = load_track_file(options_.track_path);
  if (auto* e = std::get_if<TrackFileError>(&track)) return e->message;
  track_ = std::make_unique<Track>(std::move(std::get<Track>(track)));

  if (auto e = tuning_.load_initial(options_.tuning_path, options_.tuning_path_given, options_.dt_s); !e.empty())
    return e;

  World world = make_world(*track_, tuning_.initial_physics());
  loop_ = std::make_unique<SimLoop>(std::move(world), *track_, clock_);
  init_admission();
  loop_->add_publisher(this);
  loop_->set_run_mode(run_mode_from(options_.mode), options_.factor);
  if (options_.start_paused) loop_->pause();

  if (auto e = init_auth(); !e.empty()) return e;
  std::string err;
  // LCM: the control channels on a batched reader that rate-limits each sender before decode.
  options_.transport.lcm_batched_channels = {channel("INPUT"), channel("REQUEST"), channel("FRAME_REQUEST")};
  options_.transport.on_transport_drop = [this](const std::string& reason, int64_t n) {
    if (reason.rfind("malformed.", 0) != 0) return stats_.drop(reason, n);
    add_saturating(stats_.malformed, n);
    stats_.reasons.add(reason, n);
  };
  bus_ = transport::make_bus(options_.transport, &err);
  if (!bus_) return err;

  if (auto e = init_replay(); !e.empty()) return e;
  if (auto e = init_frames(); !e.empty()) log_warn("frames disabled: " + e);
  init_manoeuvres();

  auto ok = [](int id) { return id >= 0; };
  const int input_sub = bus_->subscribe(channel("INPUT"), [this](const transport::ReceivedMessage& m) { on_input_bytes(m); });
  const int request_sub =
      bus_->subscribe(channel("REQUEST"), [this](const transport::ReceivedMessage& m) { on_request_bytes(m); });
  if (!ok(input_sub) || !ok(request_sub) ||
      !ok(bus_->subscribe(channel("FRAME_REQUEST"),
                          [this](const transport::ReceivedMessage& m) { on_frame_request_bytes(m); })))
    return "transport: cannot subscribe to the server's channels";
  // What waits in the transport for the bus thread is bounded in count (so in age) per channel.
  bus_->set_queue_capacity(input_sub, kInputTransportQueue);
  bus_->set_queue_capacity(request_sub, kRequestTransportQueue);
  StatusIdentity id;
  id.instance = options_.instance;
  id.transport = bus_->kind();
  id.endpoint = bus_->endpoint();
  id.build = TUNESIM_BUILD_FINGERPRINT_TEXT;
  id.auth_mode = auth_ ? "hmac-sha256" : "insecure";
  id.state_rate_hz = static_cast<int32_t>(std::lround(1.0 / (loop_->world().params.tick_dt_s * state_every_)));
  id.start_ns = start_ns_;
  status_.set_identity(std::move(id));
  status_.note_update(loop_->world().tick, replay_mode_on_sim_thread());
  take_status(*loop_, false);  // the sim thread does not run yet
  return "";
}

std::string Server::start() {
  if (auto e = bus_->start(); !e.empty()) return e;
  publish_tuning();
  sim_stop_ = false;
  sim_thread_ = std::thread([this] { loop_->run(sim_stop_); });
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
  return "";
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
  tunesim::reply_t rep;
  rep.client_id = r.client_id;
  rep.request_id = r.request_id;
  rep.kind = r.kind;
  rep.ok = ok;
  rep.error = error;
  rep.tick = tick;
  rep.payload_json = payload.empty() ? "{}" : payload;
  replies_.complete(rep);
  ++stats_.requests_handled;
  if (!ok) log_debug("request " + std::to_string(r.request_id) + " from '" + r.client_id + "' failed: " + error);
  publish("REPLY", rep);
}

void Server::reply_error(const tunesim::request_t& r, const std::string& error) {
  reply(r, false, error, static_cast<int64_t>(status_.tick()), "{}");
}

void Server::log_publish_error(const std::string& e) { log_warn(e); }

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
  publish("INPUT_ACK", ack);
}

void Server::when_applied(SimLoop& loop, std::function<void(uint64_t)> fn) {
  // One list for everything the next tick applies, answered by that tick, or while paused at
  // the end of this update (with tick + 1): at most one callback of each kind is armed, so a
  // long pause with inputs streaming in holds nothing but this list.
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
      if (l.paused() && l.steps_pending() == 0) answer_awaiting(l.world().tick + 1);
    });
  }
}

void Server::answer_awaiting(uint64_t tick) {
  std::vector<std::function<void(uint64_t)>> ready;
  ready.swap(awaiting_tick_);
  for (auto& f : ready) f(tick);
}

// ---------------------------------------------------------------- INPUT

void Server::on_input_bytes(const transport::ReceivedMessage& m) {
  ++stats_.messages_received;
  tunesim::input_t in;
  if (!decode_input(m.data, m.size, in)) {
    ++stats_.malformed;
    stats_.reasons.add("malformed.INPUT");
    log_debug("malformed INPUT (" + std::to_string(m.size) + " bytes) ignored");
    return;
  }
  // Lengths (decode), then values, then authentication; only then any state (seq, clients).
  std::string err = validate_client_id("input_t", in.client_id);
  if (err.empty()) err = validate_input(in);
  if (!authentic(m, "INPUT", in.client_id)) return;
  if (err.empty()) {
    stats_.saw_client(in.client_id);
    if (in.seq >= 0) {
      auto it = last_input_seq_.find(in.client_id);
      if (it != last_input_seq_.end() && in.seq <= it->second) {
        err = "input_t.seq = " + std::to_string(in.seq) + " must be greater than the last seq " +
              std::to_string(it->second) + " of client '" + in.client_id + "' (repeat or reordered)";
      } else {
        if (it != last_input_seq_.end() && in.seq > it->second + 1) stats_.drop("seq_gap.INPUT", in.seq - it->second - 1);
        if (it == last_input_seq_.end() && last_input_seq_.size() >= kMaxTrackedClients) last_input_seq_.clear();
        last_input_seq_[in.client_id] = in.seq;
      }
    }
  }
  if (!err.empty()) {
    ++stats_.rejected;
    log_debug("rejected INPUT: " + err);
    publish_ack(in.client_id, in.seq, false, -1, err);
    return;
  }
  admit_input(std::move(in), m.receive_time_ns);
}

// ---------------------------------------------------------------- REQUEST

void Server::on_request_bytes(const transport::ReceivedMessage& m) {
  ++stats_.messages_received;
  tunesim::request_t r;
  if (!decode_request(m.data, m.size, r)) {
    ++stats_.malformed;
    stats_.reasons.add("malformed.REQUEST");
    log_debug("malformed REQUEST (" + std::to_string(m.size) + " bytes) ignored");
    return;
  }
  // Lengths (decode), then values, then authentication; only then any state (cache, clients).
  const std::string id_error = validate_client_id("request_t", r.client_id);
  const std::string value_error = id_error.empty() ? validate_request(r) : "";
  if (!authentic(m, "REQUEST", r.client_id)) return;
  if (const std::string& e = id_error; !e.empty()) {
    ++stats_.rejected;
    r.client_id = r.client_id.substr(0, kMaxClientIdChars);
    reply_error(r, e);
    return;
  }
  stats_.saw_client(r.client_id);
  if (!admit_request(m, r)) return;
  tunesim::reply_t cached;
  switch (replies_.begin(r.client_id, r.request_id, &cached)) {
    case ReplyCache::Lookup::Pending:
      ++stats_.requests_repeated;
      return;
    case ReplyCache::Lookup::Done:
      ++stats_.requests_repeated;
      ++stats_.requests_handled;
      publish("REPLY", cached);
      return;
    case ReplyCache::Lookup::New:
      break;
  }
  if (const std::string& e = value_error; !e.empty()) {
    ++stats_.rejected;
    reply_error(r, e);
    return;
  }
  handle_request(r);
}

// ---------------------------------------------------------------- FRAME_REQUEST

void Server::on_frame_request_bytes(const transport::ReceivedMessage& m) {
  ++stats_.messages_received;
  tunesim::frame_request_t r;
  if (!decode_frame_request(m.data, m.size, r)) {
    ++stats_.malformed;
    stats_.reasons.add("malformed.FRAME_REQUEST");
    return;
  }
  if (!authentic(m, "FRAME_REQUEST", r.client_id)) return;
  if (validate_client_id("frame_request_t", r.client_id).empty()) stats_.saw_client(r.client_id);
  handle_frame_request(r);
}

// ---------------------------------------------------------------- sim thread publishing

void Server::publish_state(const SimLoop& loop) {
  tunesim::state_t s;
  StateExtras extras;
  extras.replay_mode = replay_mode_on_sim_thread();
  extras.tuning_revision = tuning_.applied_revision();
  fill_state(loop, extras, s);
  publish("STATE", s);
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
  publish("EVENTS", *out);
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
      publish("EVENTS", *held);
  status_.note_update(tick, replay_mode_on_sim_thread());
}

void Server::publish_tuning() {
  publish("TUNING", tuning_.message());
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
      publish("STATUS", collect_status());
      if (bus_->kind() == "lcm") publish_tuning();  // LCM has no late-joiner durability
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace tunesim::app
