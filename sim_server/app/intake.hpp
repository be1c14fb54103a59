#pragma once
// The daemon's intake of INPUT, REQUEST and FRAME_REQUEST (bus thread): decode (lengths), then
// values (message_validation), then authentication (tag and fresh counter), and only then any
// per-client state (input seq, client ids, rate limits), fair bounded admission and the reply
// cache. What passes goes to the Outlet the server wires; nothing here touches the world.
// The sim thread takes admitted inputs with take_inputs().
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <tunesim/frame_request_t.hpp>
#include <tunesim/input_t.hpp>
#include <tunesim/reply_t.hpp>
#include <tunesim/request_t.hpp>

#include "sim_server/app/input_admission.hpp"
#include "sim_server/app/reply_cache.hpp"
#include "sim_server/app/server_stats.hpp"
#include "sim_server/transport/auth.hpp"
#include "sim_server/transport/bus.hpp"
#include "sim_server/util/result.hpp"

namespace tunesim::app {

class Intake {
 public:
  // What the server does with what passed the checks (called on the bus thread).
  struct Outlet {
    std::function<void(const tunesim::input_t&, const std::string& error)> reject_input;  // ack ok = false
    std::function<void()> inputs_queued;  // admitted inputs wait for take_inputs()
    std::function<void(const tunesim::request_t&, const std::string& error)> reply_error;  // cached
    std::function<void(const tunesim::reply_t&)> publish_reply;  // busy answers and cached repeats
    std::function<void(const tunesim::request_t&)> handle_request;
    std::function<void(const tunesim::frame_request_t&)> handle_frame_request;
    std::function<size_t()> command_queue_depth;  // SimLoop commands waiting
    std::function<int64_t()> current_tick;        // the tick a busy answer reports
  };

  Intake(ServerStats& stats, ReplyCache& replies, Outlet outlet);
  // Authentication key (null: --insecure, every message is accepted unsigned).
  void set_auth(std::unique_ptr<transport::MessageAuth> auth) { auth_ = std::move(auth); }
  // Counters stamped before this time (the daemon's start) are refused: the window is in memory.
  void set_replay_window_start_ns(int64_t start_ns) { replay_window_.set_start_ns(start_ns); }
  bool authenticated() const { return auth_ != nullptr; }

  // Bus thread: one received message of the channel.
  void on_input(const transport::ReceivedMessage& m);
  void on_request(const transport::ReceivedMessage& m);
  void on_frame_request(const transport::ReceivedMessage& m);

  // Sim thread: admitted inputs, at most AdmissionLimits::max_per_update, clients in turn;
  // true when more are waiting.
  bool take_inputs(int64_t now_ns, std::vector<InputAdmission::Item>& out) { return admission_.take(now_ns, out); }

 private:
  // True when m carries a valid tag and a fresh counter for (kind, client_id), or --insecure;
  // else counts the reason, logs at most once per sender per second, and returns false.
  bool authentic(const transport::ReceivedMessage& m, std::string_view kind, const std::string& client_id);
  // Ok when in.seq is new for its client (and records it), else the error for the ack.
  Result<void> check_sequence(const tunesim::input_t& in);
  // False when r is answered "server busy" (or dropped silently over the busy-answer rate).
  bool admit_request(const transport::ReceivedMessage& m, const tunesim::request_t& r);
  void reply_busy(const tunesim::request_t& r, const std::string& why);

  ServerStats& stats_;
  ReplyCache& replies_;
  Outlet out_;
  std::unique_ptr<transport::MessageAuth> auth_;
  transport::ReplayWindow replay_window_;
  transport::PerKeyRateLimit auth_log_limit_;
  std::map<std::string, int64_t> last_input_seq_;  // bus thread only
  InputAdmission admission_;
  ClientBuckets request_buckets_;
  ClientBuckets busy_reply_buckets_;
};

}  // namespace tunesim::app
