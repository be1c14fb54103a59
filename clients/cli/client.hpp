#pragma once
// A connection to one server instance over a Bus (LCM or DDS): requests with retry until a
// timeout (the same (client_id, request_id) on every resend, so the server answers repeats
// from its cache), inputs with acknowledgements, and the latest STATE / STATUS / TUNING /
// EVENTS as they arrive. Thread-safe; bus handlers only copy into queues.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "clients/cli/common_options.hpp"
#include "clients/cli/input_spec.hpp"
#include "clients/cli/request_spec.hpp"
#include "sim_server/transport/auth.hpp"
#include "sim_server/transport/bus.hpp"
#include "tunesim/events_t.hpp"
#include "tunesim/frame_t.hpp"
#include "tunesim/frame_request_t.hpp"
#include "tunesim/input_ack_t.hpp"
#include "tunesim/input_t.hpp"
#include "tunesim/reply_t.hpp"
#include "tunesim/request_t.hpp"
#include "tunesim/state_t.hpp"
#include "tunesim/status_t.hpp"
#include "tunesim/tuning_t.hpp"

namespace tunesim::cli {

// Creates the bus the options name (not started); it signs what it sends with the key file
// unless --insecure. The error names the transport, or the key file, and the cause.
Result<std::unique_ptr<transport::Bus>> make_bus(const CommonOptions& o);
// The key the options name (nullopt with --insecure), or why the key file cannot be read.
Result<std::optional<transport::AuthKey>> client_key(const CommonOptions& o);

struct ReplyResult {
  bool ok = false;
  std::string error;            // server's error (names field, value, range) when !ok
  int64_t tick = 0;             // world tick when applied
  int32_t kind = 0;
  nlohmann::json payload;       // reply payload_json parsed (null if not JSON)
  std::string payload_text;
  int64_t request_id = 0;
  int attempts = 0;             // sends, 1 = no retry
  double latency_ms = 0;        // first send to reply
};

struct AckResult {
  bool ok = false;
  std::string error;
  int64_t seq = 0;
  int64_t applied_tick = -1;
  int attempts = 0;
  double latency_ms = 0;
};

struct FrameResult {
  tunesim::frame_t frame;
  int attempts = 0;
  int crc_failures = 0;         // replies discarded because crc32 / size did not match
  double latency_ms = 0;
};

struct StateMessage {
  tunesim::state_t state;
  std::vector<uint8_t> encoded;  // as received (auth fields included)
};

class Client {
 public:
  // Connects and starts the bus, or says why it cannot.
  static Result<std::unique_ptr<Client>> connect(const CommonOptions& o);
  ~Client();

  const CommonOptions& options() const { return opts_; }
  std::string channel(std::string_view name) const;  // TUNESIM/<instance>/<name>, name from msgs/channels.hpp
  transport::Bus& bus() { return *bus_; }

  // Sends the request and waits for its reply, resending on silence until timeout_s.
  // The error says why no reply came (timeout, publish failure); a reply with ok=false (the
  // server refused) is a value, with the server's reason in ReplyResult::error.
  Result<ReplyResult> request(const RequestSpec& r, double timeout_s = -1);

  // Publishes an input; waits for the acknowledgement when wait_ack. The seq is new per call;
  // an unacknowledged input is resent with the same seq until timeout.
  // As for request: an acknowledgement with ok=false is a value, no acknowledgement an error.
  Result<AckResult> send_input(const InputSpec& in, bool wait_ack, double timeout_s = -1);

  // The same two for callers that choose the ids themselves (tests of repeats, stale seqs, other
  // clients' ids): the message is sent exactly as built, signed as every message is. A request
  // must carry this client's id (only its replies are awaited); its raw reply is returned. An
  // input may carry any id when !wait_ack.
  Result<tunesim::reply_t> send_request(const tunesim::request_t& r, double timeout_s = -1, int* attempts = nullptr);
  Result<AckResult> send_input_message(const tunesim::input_t& msg, bool wait_ack, double timeout_s = -1);
  int64_t next_seq();

  // Sees, on the bus thread, every message on this client's channels that passes the
  // authentication check (of any client id, awaited or not), e.g. to keep a history; null
  // removes it. It must not call set_observer. Blocks until a running call has returned.
  using Observer = std::function<void(const transport::ReceivedMessage&)>;
  void set_observer(Observer observer);

  // Fetches one frame, checking crc32 and size; resends (same request id) on loss or a bad CRC.
  Result<FrameResult> fetch_frame(tunesim::frame_request_t req, double timeout_s = -1);
  int64_t next_request_id() { return next_request_id_++; }

  // STATE: the latest one, or wait for one newer than after_tick (after_tick = -1: any).
  std::optional<tunesim::state_t> latest_state();
  // The latest STATE with the bytes it was decoded from (for a by-name view of its fields).
  std::optional<StateMessage> latest_state_message();
  std::optional<tunesim::state_t> wait_state(int64_t after_tick, double timeout_s);
  // Every STATE received since the last call (queued while enabled), oldest first.
  void set_state_queue(bool enabled);
  std::optional<tunesim::state_t> pop_state(double timeout_s);
  uint64_t states_received();

  std::optional<tunesim::status_t> latest_status();
  std::optional<tunesim::status_t> wait_status(double timeout_s);
  std::optional<tunesim::tuning_t> latest_tuning();
  // EVENTS received since the last call.
  std::deque<tunesim::events_t> take_events();
  // Why the last refused message was refused (no or wrong tag), empty when none was.
  std::string auth_error();

 private:
  Client(CommonOptions o, std::unique_ptr<transport::Bus> bus);
  // Publishes bytes on ch, then waits (mutex_ held via lock) until answered(): true; resends
  // after interval_s (doubling up to max_interval_s), or at once when resend_now() (may be null),
  // until timeout_s: false. Counts sends in *attempts; the error is a publish failure.
  Result<bool> send_until(std::unique_lock<std::mutex>& lock, const std::string& ch, const std::vector<uint8_t>& bytes,
                          double timeout_s, double interval_s, double max_interval_s,
                          const std::function<bool()>& answered, const std::function<bool()>& resend_now,
                          int* attempts);
  // False (and remembers why, when remember) when m lacks a valid tag; true with --insecure.
  bool authentic(const transport::ReceivedMessage& m, const char* what, bool remember = true);
  void observe(const transport::ReceivedMessage& m);  // hands m to the observer, if any
  Error timeout_error(const std::string& what) const;  // mutex_ held
  void on_reply(const transport::ReceivedMessage& m);
  void on_ack(const transport::ReceivedMessage& m);
  void on_state(const transport::ReceivedMessage& m);
  void on_status(const transport::ReceivedMessage& m);
  void on_tuning(const transport::ReceivedMessage& m);
  void on_events(const transport::ReceivedMessage& m);
  void on_frame(const transport::ReceivedMessage& m);

  CommonOptions opts_;
  std::unique_ptr<transport::Bus> bus_;
  std::mutex mutex_;
  std::condition_variable cv_;
  // Only answers to ids still awaited are kept (late duplicates of a retried request are dropped).
  std::set<int64_t> pending_requests_, pending_inputs_, pending_frames_;
  std::map<int64_t, tunesim::reply_t> replies_;
  std::map<int64_t, tunesim::input_ack_t> acks_;
  std::map<int64_t, tunesim::frame_t> frames_;
  std::map<int64_t, int> bad_frames_;
  std::optional<tunesim::state_t> state_;
  std::vector<uint8_t> state_bytes_;  // what state_ was decoded from
  bool queue_states_ = false;
  std::deque<tunesim::state_t> state_queue_;
  uint64_t states_received_ = 0;
  std::optional<tunesim::status_t> status_;
  uint64_t status_count_ = 0;
  std::optional<tunesim::tuning_t> tuning_;
  std::deque<tunesim::events_t> events_;
  std::atomic<int64_t> next_request_id_{0};
  std::atomic<int64_t> next_seq_{0};
  std::unique_ptr<transport::MessageAuth> verifier_;  // null with --insecure
  std::string auth_error_;
  std::mutex observer_mutex_;  // held while the observer runs
  Observer observer_;
  std::atomic<bool> observed_{false};
};

}  // namespace tunesim::cli
