#include "clients/cli/client.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <zlib.h>

#include "clients/cli/duration_text.hpp"
#include "msgs/channels.hpp"
#include "tunesim/input_t.hpp"
#include "tunesim/request_t.hpp"
#include "sim_server/transport/bus_factory.hpp"
#include "sim_server/transport/lcm_codec.hpp"

namespace tunesim::cli {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Request ids and input seqs start from the wall clock in microseconds, so a later process that
// reuses a client id (same pid) never collides with the server's reply cache or seq history.
int64_t fresh_id_base() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// The daemon's answer to a resend of a seq it has seen (intake.cpp: "... (repeat or reordered)"):
// it says nothing about whether the first copy was applied.
bool is_repeat_rejection(const tunesim::input_ack_t& a) { return !a.ok && a.error.find("repeat") != std::string::npos; }

// Marks an id as awaited for the lifetime of a call (callers hold the client's mutex).
class PendingGuard {
 public:
  PendingGuard(std::set<int64_t>& set, int64_t id) : set_(set), id_(id) { set_.insert(id_); }
  ~PendingGuard() { set_.erase(id_); }

 private:
  std::set<int64_t>& set_;
  int64_t id_;
};

}  // namespace

Result<std::optional<transport::AuthKey>> client_key(const CommonOptions& o) {
  if (o.insecure) return std::optional<transport::AuthKey>();
  auto key = transport::load_key_file(o.key_file.empty() ? transport::default_key_path() : o.key_file, false);
  if (auto* e = key.if_error()) return *e;
  return std::optional<transport::AuthKey>(*key);
}

Result<std::unique_ptr<transport::Bus>> make_bus(const CommonOptions& o) {
  transport::TransportOptions t = transport_options(o);
  auto key = client_key(o);
  if (auto* e = key.if_error()) return *e;
  t.sign_key = *key;
  return transport::make_bus(t);
}

Client::Client(CommonOptions o, std::unique_ptr<transport::Bus> bus) : opts_(std::move(o)), bus_(std::move(bus)) {
  next_request_id_ = fresh_id_base();
  next_seq_ = fresh_id_base();
}

Client::~Client() {
  if (bus_) bus_->stop();
}

std::string Client::channel(std::string_view name) const { return tunesim::channels::name(opts_.instance, name); }

Result<std::unique_ptr<Client>> Client::connect(const CommonOptions& o) {
  auto bus = make_bus(o);
  if (auto* e = bus.if_error()) return *e;
  std::unique_ptr<Client> c(new Client(o, std::move(*bus)));
  if (auto key = client_key(o); key && *key) c->verifier_ = std::make_unique<transport::MessageAuth>(**key);
  Client* self = c.get();
  auto& b = *c->bus_;
  b.subscribe(c->channel(tunesim::channels::kReply), [self](const transport::ReceivedMessage& m) { self->on_reply(m); });
  b.subscribe(c->channel(tunesim::channels::kInputAck), [self](const transport::ReceivedMessage& m) { self->on_ack(m); });
  b.subscribe(c->channel(tunesim::channels::kState), [self](const transport::ReceivedMessage& m) { self->on_state(m); });
  b.subscribe(c->channel(tunesim::channels::kStatus), [self](const transport::ReceivedMessage& m) { self->on_status(m); });
  b.subscribe(c->channel(tunesim::channels::kTuning), [self](const transport::ReceivedMessage& m) { self->on_tuning(m); });
  b.subscribe(c->channel(tunesim::channels::kEvents), [self](const transport::ReceivedMessage& m) { self->on_events(m); });
  b.subscribe(c->channel(tunesim::channels::kFrame), [self](const transport::ReceivedMessage& m) { self->on_frame(m); });
  if (auto started = b.start(); !started) return started.error();
  return c;
}

bool Client::authentic(const transport::ReceivedMessage& m, const char* what, bool remember) {
  if (!verifier_ || verifier_->verify(m.data, m.size) == transport::AuthCheck::Ok) return true;
  if (!remember) return false;
  std::lock_guard<std::mutex> lock(mutex_);
  auth_error_ = std::string(what) + " on " + std::string(m.channel) +
                " has no valid authentication tag: is the server using another key file? (--key-file)";
  cv_.notify_all();
  return false;
}

void Client::set_observer(Observer observer) {
  std::lock_guard<std::mutex> lock(observer_mutex_);
  observer_ = std::move(observer);
  observed_ = static_cast<bool>(observer_);
}

void Client::observe(const transport::ReceivedMessage& m) {
  if (!observed_) return;
  std::lock_guard<std::mutex> lock(observer_mutex_);
  if (observer_) observer_(m);
}

std::string Client::auth_error() {
  std::lock_guard<std::mutex> lock(mutex_);
  return auth_error_;
}

Error Client::timeout_error(const std::string& what) const {
  if (opts_.insecure)
    return error(what + " (with --insecure nothing is signed: a server that checks authentication ignores it)");
  if (auth_error_.empty()) return error(what);
  return error(auth_error_ + "; " + what + " (every answer was refused)");
}

void Client::on_reply(const transport::ReceivedMessage& m) {
  tunesim::reply_t r;
  if (!transport::decode_message(m, r)) return;
  const bool mine = r.client_id == opts_.client_id;  // others' replies only matter to an observer
  if ((!mine && !observed_) || !authentic(m, "reply", mine)) return;
  observe(m);
  if (!mine) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (!pending_requests_.count(r.request_id)) return;
  replies_[r.request_id] = std::move(r);
  cv_.notify_all();
}

void Client::on_ack(const transport::ReceivedMessage& m) {
  tunesim::input_ack_t a;
  if (!transport::decode_message(m, a)) return;
  const bool mine = a.client_id == opts_.client_id;
  if ((!mine && !observed_) || !authentic(m, "input acknowledgement", mine)) return;
  observe(m);
  if (!mine) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (!pending_inputs_.count(a.seq)) return;
  // A resend of an input that reached the server is rejected as a repeat, and that rejection may
  // come before the original acknowledgement (applied, or refused e.g. during a replay): it never
  // replaces the original, which always replaces it.
  auto it = acks_.find(a.seq);
  if (it != acks_.end() && !is_repeat_rejection(it->second)) return;
  acks_[a.seq] = std::move(a);
  cv_.notify_all();
}

void Client::on_state(const transport::ReceivedMessage& m) {
  tunesim::state_t s;
  if (!transport::decode_message(m, s) || !authentic(m, "STATE")) return;
  observe(m);
  std::lock_guard<std::mutex> lock(mutex_);
  ++states_received_;
  if (queue_states_) state_queue_.push_back(s);
  state_ = std::move(s);
  state_bytes_.assign(m.data, m.data + m.size);
  cv_.notify_all();
}

void Client::on_status(const transport::ReceivedMessage& m) {
  tunesim::status_t s;
  if (!transport::decode_message(m, s) || !authentic(m, "STATUS")) return;
  observe(m);
  std::lock_guard<std::mutex> lock(mutex_);
  status_ = std::move(s);
  ++status_count_;
  cv_.notify_all();
}

void Client::on_tuning(const transport::ReceivedMessage& m) {
  tunesim::tuning_t t;
  if (!transport::decode_message(m, t) || !authentic(m, "TUNING")) return;
  observe(m);
  std::lock_guard<std::mutex> lock(mutex_);
  tuning_ = std::move(t);
  cv_.notify_all();
}

void Client::on_events(const transport::ReceivedMessage& m) {
  tunesim::events_t e;
  if (!transport::decode_message(m, e) || !authentic(m, "EVENTS")) return;
  observe(m);
  std::lock_guard<std::mutex> lock(mutex_);
  events_.push_back(std::move(e));
  if (events_.size() > 100000) events_.pop_front();
  cv_.notify_all();
}

void Client::on_frame(const transport::ReceivedMessage& m) {
  tunesim::frame_t f;
  if (!transport::decode_message(m, f)) return;
  const bool mine = f.client_id == opts_.client_id;
  if ((!mine && !observed_) || !authentic(m, "frame", mine)) return;
  observe(m);
  if (!mine) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (!pending_frames_.count(f.request_id)) return;
  // End-to-end check: a frame whose bytes do not match its crc32 is discarded (and re-requested).
  if (f.ok && (f.size != static_cast<int32_t>(f.data.size()) ||
               static_cast<uint32_t>(::crc32_z(0, f.data.data(), f.data.size())) != static_cast<uint32_t>(f.crc32))) {
    ++bad_frames_[f.request_id];
    cv_.notify_all();
    return;
  }
  frames_[f.request_id] = std::move(f);
  cv_.notify_all();
}

Result<bool> Client::send_until(std::unique_lock<std::mutex>& lock, const std::string& ch,
                                const std::vector<uint8_t>& bytes, double timeout_s, double interval_s,
                                double max_interval_s, const std::function<bool()>& answered,
                                const std::function<bool()>& resend_now, int* attempts) {
  const Clock::time_point deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  while (true) {
    lock.unlock();
    Result<void> published = bus_->publish(ch, bytes.data(), bytes.size());
    lock.lock();
    ++*attempts;
    if (!published) return published.error();
    const Clock::time_point resend_at = std::min(
        deadline, Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(interval_s)));
    bool resend = false;
    if (cv_.wait_until(lock, resend_at, [&] { return answered() || (resend_now && (resend = resend_now())); })) {
      if (!resend) return true;
      continue;  // e.g. a corrupt frame: ask again at once
    }
    if (Clock::now() >= deadline) return false;
    interval_s = std::min(max_interval_s, interval_s * 2);
  }
}

Result<ReplyResult> Client::request(const RequestSpec& spec, double timeout_s) {
  tunesim::request_t r{};
  r.client_id = opts_.client_id;
  r.request_id = next_request_id_++;
  r.kind = static_cast<int32_t>(spec.kind);
  r.count = spec.count;
  r.mode = spec.mode;
  r.factor = spec.factor;
  r.tick = spec.tick;
  r.from_tick = spec.from_tick;
  r.to_tick = spec.to_tick;
  r.text = spec.text;
  r.overwrite = spec.overwrite;
  const auto t0 = Clock::now();
  int attempts = 0;
  Result<tunesim::reply_t> rep = send_request(r, timeout_s, &attempts);
  if (!rep) return rep.error();
  ReplyResult out;
  out.ok = rep->ok;
  out.error = rep->error;
  out.tick = rep->tick;
  out.kind = rep->kind;
  out.payload_text = rep->payload_json;
  out.payload = nlohmann::json::parse(rep->payload_json, nullptr, false);
  if (out.payload.is_discarded()) out.payload = nullptr;
  out.request_id = r.request_id;
  out.attempts = attempts;
  out.latency_ms = ms_since(t0);
  return out;
}

Result<tunesim::reply_t> Client::send_request(const tunesim::request_t& r, double timeout_s, int* attempts_out) {
  if (timeout_s <= 0) timeout_s = opts_.timeout_s;
  if (r.client_id != opts_.client_id) {
    return Error{"request_t.client_id = '" + r.client_id + "': only this client's id '" + opts_.client_id +
                     "' gets its replies awaited",
                 "request_t.client_id", r.client_id, "'" + opts_.client_id + "'"};
  }
  const std::vector<uint8_t> bytes = transport::encode_message(r);
  int attempts = 0;
  std::unique_lock<std::mutex> lock(mutex_);
  PendingGuard pending(pending_requests_, r.request_id);
  Result<bool> answered = send_until(lock, channel(tunesim::channels::kRequest), bytes, timeout_s,
                                     opts_.retry_interval_s, 1.0, [&] { return replies_.count(r.request_id) > 0; },
                                     nullptr, &attempts);
  if (attempts_out) *attempts_out = attempts;
  if (!answered) return answered.error();
  if (!*answered) {
    const auto kind = static_cast<RequestKind>(r.kind);
    return timeout_error(std::string("timeout: no reply to ") + to_string(kind) + " (request " +
                         std::to_string(r.request_id) + ") within " + decimal_text(timeout_s) + " s after " +
                         std::to_string(attempts) + " attempts on " + bus_->kind() + " " + bus_->endpoint() +
                         " instance '" + opts_.instance + "'; is tunesim-server running?");
  }
  tunesim::reply_t rep = std::move(replies_[r.request_id]);
  replies_.erase(r.request_id);
  return rep;
}

Result<AckResult> Client::send_input(const InputSpec& in, bool wait_ack, double timeout_s) {
  tunesim::input_t msg{};
  msg.client_id = opts_.client_id;
  msg.seq = next_seq_++;
  msg.value_mask = in.mask();
  msg.throttle = in.throttle.value_or(0);
  msg.brake = in.brake.value_or(0);
  msg.steer = in.steer.value_or(0);
  msg.handbrake = in.handbrake.value_or(0);
  msg.event_count = static_cast<int32_t>(in.events.size());
  msg.events = in.events;
  return send_input_message(msg, wait_ack, timeout_s);
}

Result<AckResult> Client::send_input_message(const tunesim::input_t& msg, bool wait_ack, double timeout_s) {
  if (timeout_s <= 0) timeout_s = opts_.timeout_s;
  const std::vector<uint8_t> bytes = transport::encode_message(msg);
  const std::string ch = channel(tunesim::channels::kInput);
  if (!wait_ack) {
    if (Result<void> sent = bus_->publish(ch, bytes.data(), bytes.size()); !sent) return sent.error();
    AckResult a;
    a.ok = true;
    a.seq = msg.seq;
    a.attempts = 1;
    return a;
  }
  if (msg.client_id != opts_.client_id) {
    return Error{"input_t.client_id = '" + msg.client_id + "': only this client's id '" + opts_.client_id +
                     "' gets its acknowledgements awaited",
                 "input_t.client_id", msg.client_id, "'" + opts_.client_id + "'"};
  }
  const auto t0 = Clock::now();
  int attempts = 0;
  std::unique_lock<std::mutex> lock(mutex_);
  PendingGuard pending(pending_inputs_, msg.seq);
  Result<bool> answered = send_until(lock, ch, bytes, timeout_s, opts_.retry_interval_s, 1.0,
                                     [&] { return acks_.count(msg.seq) > 0; }, nullptr, &attempts);
  if (!answered) return answered.error();
  if (!*answered) {
    return timeout_error("timeout: no acknowledgement of input seq " + std::to_string(msg.seq) + " within " +
                         decimal_text(timeout_s) + " s after " + std::to_string(attempts) + " attempts on " +
                         bus_->kind() + " " + bus_->endpoint() + " instance '" + opts_.instance +
                         "'; is tunesim-server running?");
  }
  tunesim::input_ack_t a = acks_[msg.seq];
  if (attempts > 1 && is_repeat_rejection(a)) {
    // The first copy reached the server; its acknowledgement (applied at a tick, or refused, e.g.
    // "not applied" during a replay) is late or lost. Wait for it until the timeout, at least
    // 200 ms; without it, whether the input took effect is unknown, and that is what is said.
    const double left_s = std::max(0.2, timeout_s - ms_since(t0) / 1000.0);
    cv_.wait_for(lock, std::chrono::duration<double>(left_s), [&] { return !is_repeat_rejection(acks_[msg.seq]); });
    a = acks_[msg.seq];
    if (is_repeat_rejection(a)) {
      acks_.erase(msg.seq);
      return timeout_error("input seq " + std::to_string(msg.seq) + " reached the server (a resend was refused as a "
                           "repeat) but its acknowledgement did not arrive within " + decimal_text(timeout_s) +
                           " s: whether it was applied is unknown (see `tunesim status` or STATE)");
    }
  }
  acks_.erase(msg.seq);
  AckResult out;
  out.ok = a.ok;
  out.error = a.error;
  out.seq = a.seq;
  out.applied_tick = a.applied_tick;
  out.attempts = attempts;
  out.latency_ms = ms_since(t0);
  return out;
}

Result<FrameResult> Client::fetch_frame(tunesim::frame_request_t req, double timeout_s) {
  if (timeout_s <= 0) timeout_s = opts_.timeout_s;
  req.client_id = opts_.client_id;
  req.request_id = next_request_id_++;
  const std::vector<uint8_t> bytes = transport::encode_message(req);
  const auto t0 = Clock::now();
  int attempts = 0;
  std::unique_lock<std::mutex> lock(mutex_);
  PendingGuard pending(pending_frames_, req.request_id);
  int bad_seen = 0;
  // Rendering takes a while: resend after a generous silence, or at once after a corrupt frame.
  Result<bool> answered = send_until(
      lock, channel(tunesim::channels::kFrameRequest), bytes, timeout_s, std::max(0.5, opts_.retry_interval_s), 2.0,
      [&] { return frames_.count(req.request_id) > 0; },
      [&] {
        int bad = bad_frames_[req.request_id];
        if (bad <= bad_seen) return false;
        bad_seen = bad;
        return true;
      },
      &attempts);
  if (!answered) return answered.error();
  if (!*answered) {
    Error e = timeout_error("timeout: no valid frame for request " + std::to_string(req.request_id) + " within " +
                            decimal_text(timeout_s) + " s after " + std::to_string(attempts) + " attempts (" +
                            std::to_string(bad_frames_[req.request_id]) + " failed the crc32 check) on " +
                            bus_->kind() + " " + bus_->endpoint() + " instance '" + opts_.instance + "'");
    bad_frames_.erase(req.request_id);
    return e;
  }
  FrameResult out;
  out.frame = std::move(frames_[req.request_id]);
  frames_.erase(req.request_id);
  out.crc_failures = bad_frames_[req.request_id];
  bad_frames_.erase(req.request_id);
  out.attempts = attempts;
  out.latency_ms = ms_since(t0);
  return out;
}

int64_t Client::next_seq() { return next_seq_++; }

std::optional<tunesim::state_t> Client::latest_state() {
  std::lock_guard<std::mutex> lock(mutex_);
  return state_;
}

std::optional<StateMessage> Client::latest_state_message() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!state_) return std::nullopt;
  return StateMessage{*state_, state_bytes_};
}

std::optional<tunesim::state_t> Client::wait_state(int64_t after_tick, double timeout_s) {
  std::unique_lock<std::mutex> lock(mutex_);
  uint64_t seen = states_received_;
  bool ok = cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] {
    return state_ && (after_tick < 0 ? states_received_ > 0 : state_->tick > after_tick) &&
           (after_tick >= 0 || states_received_ >= seen);
  });
  if (!ok) return std::nullopt;
  return state_;
}

void Client::set_state_queue(bool enabled) {
  std::lock_guard<std::mutex> lock(mutex_);
  queue_states_ = enabled;
  state_queue_.clear();
}

std::optional<tunesim::state_t> Client::pop_state(double timeout_s) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return !state_queue_.empty(); }))
    return std::nullopt;
  tunesim::state_t s = std::move(state_queue_.front());
  state_queue_.pop_front();
  return s;
}

uint64_t Client::states_received() {
  std::lock_guard<std::mutex> lock(mutex_);
  return states_received_;
}

std::optional<tunesim::status_t> Client::latest_status() {
  std::lock_guard<std::mutex> lock(mutex_);
  return status_;
}

std::optional<tunesim::status_t> Client::wait_status(double timeout_s) {
  std::unique_lock<std::mutex> lock(mutex_);
  uint64_t seen = status_count_;
  if (!cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return status_count_ > seen; }))
    return std::nullopt;
  return status_;
}

std::optional<tunesim::tuning_t> Client::latest_tuning() {
  std::lock_guard<std::mutex> lock(mutex_);
  return tuning_;
}

std::deque<tunesim::events_t> Client::take_events() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::deque<tunesim::events_t> out;
  out.swap(events_);
  return out;
}

}  // namespace tunesim::cli
