#include "sim_server/app/intake.hpp"

#include "msgs/channels.hpp"
#include "sim_server/app/log.hpp"
#include "sim_server/app/message_validation.hpp"
#include "sim_server/transport/lcm_codec.hpp"

namespace tunesim::app {

namespace {
constexpr size_t kMaxTrackedClients = 100000;  // input sequence state kept per client id
constexpr double kRequestRateHz = 200;         // per client: far above any tool's need
constexpr double kRequestBurst = 50;
constexpr double kBusyReplyRateHz = 20;        // busy answers per client, so a flood gets no reply flood
constexpr size_t kMaxQueuedCommands = 256;     // requests wait at most ~one update behind these
constexpr int64_t kMaxRequestAgeNs = 100'000'000;
}  // namespace

Intake::Intake(ServerStats& stats, ReplyCache& replies, Outlet outlet)
    : stats_(stats),
      replies_(replies),
      out_(std::move(outlet)),
      admission_(AdmissionLimits{}, stats),
      request_buckets_(kRequestRateHz, kRequestBurst, AdmissionLimits{}.max_clients),
      busy_reply_buckets_(kBusyReplyRateHz, kBusyReplyRateHz, AdmissionLimits{}.max_clients) {}

// ---------------------------------------------------------------- INPUT

void Intake::on_input(const transport::ReceivedMessage& m) {
  ++stats_.messages_received;
  tunesim::input_t in;
  if (!decode_input(m.data, m.size, in)) {
    ++stats_.malformed;
    stats_.reasons.add("malformed.INPUT");
    log_debug("malformed INPUT (" + std::to_string(m.size) + " bytes) ignored");
    return;
  }
  // Lengths (decode), then values, then authentication; only then any state (seq, clients).
  Result<void> checked = validate_client_id("input_t", in.client_id);
  if (checked) checked = validate_input(in);
  if (!authentic(m, channels::kInput, in.client_id)) return;
  if (checked) {
    stats_.saw_client(in.client_id);
    checked = check_sequence(in);
  }
  if (!checked) {
    ++stats_.rejected;
    log_debug("rejected INPUT: " + checked.error().message);
    out_.reject_input(in, checked.error().message);
    return;
  }
  if (admission_.offer(std::move(in), m.receive_time_ns, transport::monotonic_ns()) == InputAdmission::Offer::Queued)
    out_.inputs_queued();
}

Result<void> Intake::check_sequence(const tunesim::input_t& in) {
  if (in.seq < 0) return {};  // unsequenced
  auto it = last_input_seq_.find(in.client_id);
  if (it != last_input_seq_.end() && in.seq <= it->second)
    return error("input_t.seq = " + std::to_string(in.seq) + " must be greater than the last seq " +
                 std::to_string(it->second) + " of client '" + in.client_id + "' (repeat or reordered)");
  if (it != last_input_seq_.end() && in.seq > it->second + 1) stats_.drop("seq_gap.INPUT", in.seq - it->second - 1);
  if (it == last_input_seq_.end() && last_input_seq_.size() >= kMaxTrackedClients) last_input_seq_.clear();
  last_input_seq_[in.client_id] = in.seq;
  return {};
}

// ---------------------------------------------------------------- REQUEST

void Intake::on_request(const transport::ReceivedMessage& m) {
  ++stats_.messages_received;
  tunesim::request_t r;
  if (!decode_request(m.data, m.size, r)) {
    ++stats_.malformed;
    stats_.reasons.add("malformed.REQUEST");
    log_debug("malformed REQUEST (" + std::to_string(m.size) + " bytes) ignored");
    return;
  }
  // Lengths (decode), then values, then authentication; only then any state (cache, clients).
  const std::string id_error = validate_client_id("request_t", r.client_id).message();
  const std::string value_error = id_error.empty() ? validate_request(r).message() : "";
  if (!authentic(m, channels::kRequest, r.client_id)) return;
  if (const std::string& e = id_error; !e.empty()) {
    ++stats_.rejected;
    r.client_id = r.client_id.substr(0, kMaxClientIdChars);
    out_.reply_error(r, e);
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
      out_.publish_reply(cached);
      return;
    case ReplyCache::Lookup::New:
      break;
  }
  if (const std::string& e = value_error; !e.empty()) {
    ++stats_.rejected;
    out_.reply_error(r, e);
    return;
  }
  out_.handle_request(r);
}

bool Intake::admit_request(const transport::ReceivedMessage& m, const tunesim::request_t& r) {
  const int64_t now = transport::monotonic_ns();
  std::string why;
  if (now - m.receive_time_ns > kMaxRequestAgeNs) {
    stats_.drop("stale_request");
    why = "server busy: the request waited " + std::to_string((now - m.receive_time_ns) / 1000000) +
          " ms to be read (at most " + std::to_string(kMaxRequestAgeNs / 1000000) + " ms); retry";
  } else if (!request_buckets_.take(r.client_id, now)) {
    stats_.drop("rate_limited.REQUEST");
    why = "server busy: client '" + r.client_id + "' sent more than " + std::to_string(static_cast<int>(kRequestRateHz)) +
          " requests per second; retry later";
  } else if (const size_t depth = out_.command_queue_depth(); depth > kMaxQueuedCommands) {
    stats_.drop("queue_full.REQUEST");
    why = "server busy: " + std::to_string(depth) + " commands wait for the sim thread (at most " +
          std::to_string(kMaxQueuedCommands) + "); retry";
  } else {
    return true;
  }
  if (busy_reply_buckets_.take(r.client_id, now)) reply_busy(r, why);
  return false;
}

void Intake::reply_busy(const tunesim::request_t& r, const std::string& why) {
  // Not cached: a retry with the same request id is handled afresh once the server has room.
  out_.publish_reply(make_reply(r, false, why, out_.current_tick(), "{}"));
}

// ---------------------------------------------------------------- FRAME_REQUEST

void Intake::on_frame_request(const transport::ReceivedMessage& m) {
  ++stats_.messages_received;
  tunesim::frame_request_t r;
  if (!decode_frame_request(m.data, m.size, r)) {
    ++stats_.malformed;
    stats_.reasons.add("malformed.FRAME_REQUEST");
    return;
  }
  if (!authentic(m, channels::kFrameRequest, r.client_id)) return;
  if (validate_client_id("frame_request_t", r.client_id)) stats_.saw_client(r.client_id);
  out_.handle_frame_request(r);
}

// ---------------------------------------------------------------- authentication

bool Intake::authentic(const transport::ReceivedMessage& m, std::string_view kind, const std::string& client_id) {
  if (!auth_) return true;
  int64_t counter = 0;
  transport::AuthCheck check = auth_->verify(m.data, m.size, &counter);
  // The counter is recorded only for a valid tag: a forger cannot advance anyone's window.
  if (check == transport::AuthCheck::Ok)
    check = replay_window_.accept(std::string(kind) + "/" + client_id, counter, transport::realtime_ns());
  if (check == transport::AuthCheck::Ok) return true;
  ++stats_.rejected;
  stats_.reasons.add(transport::auth_reason(check));
  const std::string sender = client_id.substr(0, 64);
  if (auth_log_limit_.allow(sender, m.receive_time_ns))
    log_warn(std::string(kind) + " from '" + sender + "' rejected: " + transport::auth_explanation(check) +
             " (at most one line per sender per second)");
  return false;
}

}  // namespace tunesim::app
