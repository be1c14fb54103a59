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
constexpr size_t kMaxCommandQueue = 20000;     // inputs beyond this are dropped (counted)
constexpr size_t kMaxTrackedClients = 100000;  // input sequence state kept per client id

RunMode run_mode_from(const std::string& s) {
  if (s == "factor") return RunMode::Factor;
  if (s == "max") return RunMode::AsFastAsPossible;
  return RunMode::RealTime;
}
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
  loop_->add_publisher(this);
  loop_->set_run_mode(run_mode_from(options_.mode), options_.factor);
  if (options_.start_paused) loop_->pause();

  std::string err;
  bus_ = transport::make_bus(options_.transport, &err);
  if (!bus_) return err;

  if (auto e = init_replay(); !e.empty()) return e;
  if (auto e = init_frames(); !e.empty()) log_warn("frames disabled: " + e);

  auto ok = [](int id) { return id >= 0; };
  if (!ok(bus_->subscribe(channel("INPUT"), [this](const transport::ReceivedMessage& m) { on_input_bytes(m); })) ||
      !ok(bus_->subscribe(channel("REQUEST"), [this](const transport::ReceivedMessage& m) { on_request_bytes(m); })) ||
      !ok(bus_->subscribe(channel("FRAME_REQUEST"),
                          [this](const transport::ReceivedMessage& m) { on_frame_request_bytes(m); })))
    return "transport: cannot subscribe to the server's channels";
  {
    std::lock_guard<std::mutex> lock(summary_mutex_);
    summary_.tick = loop_->world().tick;
    summary_.tick_dt_s = loop_->world().params.tick_dt_s;
    summary_.paused = loop_->paused();
    summary_.run_mode = static_cast<int8_t>(loop_->run_mode());
    summary_.speed_factor = loop_->speed_factor();
  }
  return "";
}

std::string Server::start() {
  if (auto e = bus_->start(); !e.empty()) return e;
  publish_tuning();
  window_start_ns_ = transport::monotonic_ns();
  window_start_ticks_ = 0;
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
           std::to_string(options_.dt_s) + " s, mode " + options_.mode + ", STATE every " +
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
  if (auto e = transport::publish_message(*bus_, channel("REPLY"), rep); !e.empty()) log_warn(e);
}

void Server::reply_error(const tunesim::request_t& r, const std::string& error) {
  int64_t tick = 0;
  {
    std::lock_guard<std::mutex> lock(summary_mutex_);
    tick = static_cast<int64_t>(summary_.tick);
  }
  reply(r, false, error, tick, "{}");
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
  if (auto e = transport::publish_message(*bus_, channel("INPUT_ACK"), ack); !e.empty()) log_warn(e);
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
  std::string err = validate_client_id("input_t", in.client_id);
  if (err.empty()) {
    stats_.saw_client(in.client_id);
    if (in.seq >= 0) {
      auto it = last_input_seq_.find(in.client_id);
      if (it != last_input_seq_.end() && in.seq <= it->second) {
        err = "input_t.seq = " + std::to_string(in.seq) + " must be greater than the last seq " +
              std::to_string(it->second) + " of client '" + in.client_id + "' (repeat or reordered)";
      } else {
        if (it != last_input_seq_.end() && in.seq > it->second + 1) stats_.dropped += in.seq - it->second - 1;
        if (it == last_input_seq_.end() && last_input_seq_.size() >= kMaxTrackedClients) last_input_seq_.clear();
        last_input_seq_[in.client_id] = in.seq;
      }
    }
  }
  if (err.empty()) err = validate_input(in);
  if (!err.empty()) {
    ++stats_.rejected;
    log_debug("rejected INPUT: " + err);
    publish_ack(in.client_id, in.seq, false, -1, err);
    return;
  }
  if (loop_->queue_depth() > kMaxCommandQueue) {
    ++stats_.dropped;
    publish_ack(in.client_id, in.seq, false, -1, "server command queue is full (" + std::to_string(kMaxCommandQueue) +
                                                     " commands): input dropped");
    return;
  }
  loop_->post([this, in = std::move(in)](SimLoop& loop) {
    TickInputs& live = loop.live_inputs();
    if (live.events.size() + in.events.size() > kMaxEventsPerTick) {  // held while paused; history keeps 255
      ++stats_.rejected;
      publish_ack(in.client_id, in.seq, false, -1,
                  "input_t.events: " + std::to_string(live.events.size()) + " events already wait for the next tick; at most " +
                      std::to_string(kMaxEventsPerTick) + " per tick (step or play first)");
      return;
    }
    const int mask = static_cast<uint8_t>(in.value_mask);
    if (mask & tunesim::input_t::THROTTLE) live.values.throttle = in.throttle;
    if (mask & tunesim::input_t::BRAKE) live.values.brake = in.brake;
    if (mask & tunesim::input_t::STEER) live.values.steer = in.steer;
    if (mask & tunesim::input_t::HANDBRAKE) live.values.handbrake = in.handbrake;
    for (int8_t e : in.events) live.events.push_back(static_cast<InputEvent>(e));
    ++stats_.inputs_applied;
    when_applied(loop, [this, id = in.client_id, seq = in.seq](uint64_t tick) {
      publish_ack(id, seq, true, static_cast<int64_t>(tick), "");
    });
  });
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
  if (auto e = validate_client_id("request_t", r.client_id); !e.empty()) {
    ++stats_.rejected;
    r.client_id = r.client_id.substr(0, kMaxClientIdChars);
    reply_error(r, e);
    return;
  }
  stats_.saw_client(r.client_id);
  tunesim::reply_t cached;
  switch (replies_.begin(r.client_id, r.request_id, &cached)) {
    case ReplyCache::Lookup::Pending:
      ++stats_.requests_repeated;
      return;
    case ReplyCache::Lookup::Done:
      ++stats_.requests_repeated;
      ++stats_.requests_handled;
      if (auto e = transport::publish_message(*bus_, channel("REPLY"), cached); !e.empty()) log_warn(e);
      return;
    case ReplyCache::Lookup::New:
      break;
  }
  if (auto e = validate_request(r); !e.empty()) {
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
  if (auto e = transport::publish_message(*bus_, channel("STATE"), s); !e.empty()) log_warn(e);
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
  if (auto err = transport::publish_message(*bus_, channel("EVENTS"), ev); !err.empty()) log_warn(err);
}

void Server::on_tick(const SimLoop& loop, const TickInputs& applied, const TickReport& report) {
  const World& w = loop.world();
  if (!loop.paused() && loop.run_mode() != RunMode::AsFastAsPossible)
    stats_.add_lateness_ns(loop.stats().last_lateness_ns);
  if (!report.events.empty()) {
    tunesim::events_t ev;
    fill_events(w, report, ev);
    if (auto e = transport::publish_message(*bus_, channel("EVENTS"), ev); !e.empty()) log_warn(e);
  }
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
  if (!pending_steps_.empty()) {
    const bool idle = loop.paused() && loop.steps_pending() == 0;
    std::vector<PendingStep> still;
    uint64_t queued = 0;  // steps of earlier pending requests not yet done
    for (auto& p : pending_steps_) {
      if (!p.anchored) {
        // Steps run after any tick that was already due when the command ran.
        p.from_tick = tick;
        p.target_tick = tick + queued + p.count;
        p.anchored = true;
      }
      queued = p.target_tick > tick ? p.target_tick - tick : 0;
      if (tick >= p.target_tick || idle) {
        nlohmann::ordered_json j;
        j["from_tick"] = p.from_tick;
        j["to_tick"] = tick;
        j["count"] = tick - p.from_tick;
        reply_ok(p.request, static_cast<int64_t>(tick), j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
      } else {
        still.push_back(std::move(p));
      }
    }
    pending_steps_.swap(still);
  }
  if (force_state_) publish_state(loop);
  std::lock_guard<std::mutex> lock(summary_mutex_);
  summary_.tick = tick;
  summary_.tick_dt_s = loop.world().params.tick_dt_s;
  summary_.paused = loop.paused();
  summary_.run_mode = static_cast<int8_t>(loop.run_mode());
  summary_.speed_factor = loop.speed_factor();
  summary_.replay_mode = replay_mode_on_sim_thread();
  summary_.ticks_total = loop.stats().ticks;
  summary_.deadline_resets = loop.stats().deadline_resets;
}

void Server::publish_tuning() {
  const tunesim::tuning_t t = tuning_.message();
  if (auto e = transport::publish_message(*bus_, channel("TUNING"), t); !e.empty()) log_warn(e);
}

// ---------------------------------------------------------------- STATUS

tunesim::status_t Server::collect_status(bool take_window) {
  std::lock_guard<std::mutex> status_lock(status_mutex_);
  SimSummary sum;
  std::string replay_json;
  {
    std::lock_guard<std::mutex> lock(summary_mutex_);
    sum = summary_;
    replay_json = replay_json_;
  }
  const int64_t now = transport::monotonic_ns();
  if (take_window) {
    const double wall_s = static_cast<double>(now - window_start_ns_) / 1e9;
    if (wall_s > 0) {
      const double ticks = static_cast<double>(sum.ticks_total - window_start_ticks_);
      achieved_rate_hz_ = ticks / wall_s;
      real_time_factor_ = ticks * sum.tick_dt_s / wall_s;
    }
    window_start_ns_ = now;
    window_start_ticks_ = sum.ticks_total;
    std::vector<int64_t> lateness = stats_.take_lateness();
    last_lateness_ = percentiles_ms(lateness);
    lateness_samples_total_ += static_cast<int64_t>(lateness.size());
    lateness_over_half_ms_total_ += std::count_if(lateness.begin(), lateness.end(), [](int64_t ns) { return ns > 500000; });
  }
  tunesim::status_t s;
  s.instance = options_.instance;
  s.transport = bus_->kind();
  s.endpoint = bus_->endpoint();
  s.build = TUNESIM_BUILD_FINGERPRINT_TEXT;
  s.uptime_s = static_cast<double>(now - start_ns_) / 1e9;
  s.tick = static_cast<int64_t>(sum.tick);
  s.sim_time_s = static_cast<double>(sum.tick) * sum.tick_dt_s;
  s.tick_dt_s = sum.tick_dt_s;
  s.paused = sum.paused;
  s.run_mode = sum.run_mode;
  s.speed_factor = sum.speed_factor;
  s.state_rate_hz = static_cast<int32_t>(std::lround(1.0 / (sum.tick_dt_s * state_every_)));
  s.achieved_tick_rate_hz = achieved_rate_hz_;
  s.real_time_factor = real_time_factor_;
  s.tick_lateness_p50_ms = last_lateness_.p50_ms;
  s.tick_lateness_p99_ms = last_lateness_.p99_ms;
  s.tick_lateness_max_ms = last_lateness_.max_ms;
  s.tick_lateness_samples = lateness_samples_total_;
  s.tick_lateness_over_0_5ms = lateness_over_half_ms_total_;
  s.deadline_resets = static_cast<int64_t>(sum.deadline_resets);
  s.command_queue_depth = static_cast<int32_t>(loop_->queue_depth());
  s.frame_queue_depth = frame_queue_depth();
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
  s.replay_mode = sum.replay_mode;
  s.recording = sum.replay_mode == 1;
  s.replaying = sum.replay_mode == 2;
  s.replay_json = replay_json.empty() ? "{}" : replay_json;
  return s;
}

void Server::run_status_loop(const std::atomic<bool>& stop) {
  int64_t next = transport::monotonic_ns() + 1000000000LL;
  while (!stop.load()) {
    const int64_t now = transport::monotonic_ns();
    if (now >= next) {
      next += 1000000000LL;
      if (now > next) next = now + 1000000000LL;
      refresh_replay_json();
      const tunesim::status_t s = collect_status(true);
      if (auto e = transport::publish_message(*bus_, channel("STATUS"), s); !e.empty()) log_warn(e);
      if (bus_->kind() == "lcm") publish_tuning();  // LCM has no late-joiner durability
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

std::string status_json(const tunesim::status_t& s) {
  nlohmann::ordered_json j;
  j["instance"] = s.instance;
  j["transport"] = s.transport;
  j["endpoint"] = s.endpoint;
  j["build"] = s.build;
  j["uptime_s"] = s.uptime_s;
  j["tick"] = s.tick;
  j["sim_time_s"] = s.sim_time_s;
  j["tick_dt_s"] = s.tick_dt_s;
  j["paused"] = s.paused;
  j["run_mode"] = s.run_mode;
  j["speed_factor"] = s.speed_factor;
  j["state_rate_hz"] = s.state_rate_hz;
  j["achieved_tick_rate_hz"] = s.achieved_tick_rate_hz;
  j["real_time_factor"] = s.real_time_factor;
  j["tick_lateness_p50_ms"] = s.tick_lateness_p50_ms;
  j["tick_lateness_p99_ms"] = s.tick_lateness_p99_ms;
  j["tick_lateness_max_ms"] = s.tick_lateness_max_ms;
  j["tick_lateness_samples"] = s.tick_lateness_samples;
  j["tick_lateness_over_0_5ms"] = s.tick_lateness_over_0_5ms;
  j["deadline_resets"] = s.deadline_resets;
  j["command_queue_depth"] = s.command_queue_depth;
  j["frame_queue_depth"] = s.frame_queue_depth;
  j["messages_received"] = s.messages_received;
  j["inputs_applied"] = s.inputs_applied;
  j["requests_handled"] = s.requests_handled;
  j["requests_repeated"] = s.requests_repeated;
  j["malformed_messages"] = s.malformed_messages;
  j["rejected_messages"] = s.rejected_messages;
  j["dropped_messages"] = s.dropped_messages;
  nlohmann::ordered_json reasons = nlohmann::ordered_json::object();
  for (int32_t i = 0; i < s.reason_count; ++i) reasons[s.reasons[i]] = s.reason_counts[i];
  j["dropped_by_reason"] = reasons;
  j["clients_seen"] = s.clients_seen;
  j["client_ids"] = s.client_ids;
  j["replay_mode"] = s.replay_mode;
  j["recording"] = s.recording;
  j["replaying"] = s.replaying;
  j["replay"] = nlohmann::json::parse(s.replay_json, nullptr, false);
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace tunesim::app
