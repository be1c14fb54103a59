#pragma once
// Test harness: the real tunesim-server as a child process on its own LCM port / DDS domain,
// and the CLI's real Client, which collects STATE, acks, replies, TUNING, STATUS and EVENTS.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include <tunesim/events_t.hpp>
#include <tunesim/frame_request_t.hpp>
#include <tunesim/frame_t.hpp>
#include <tunesim/input_ack_t.hpp>
#include <tunesim/input_t.hpp>
#include <tunesim/reply_t.hpp>
#include <tunesim/request_t.hpp>
#include <tunesim/state_t.hpp>
#include <tunesim/status_t.hpp>
#include <tunesim/tuning_t.hpp>

#include "clients/cli/client.hpp"
#include "msgs/channels.hpp"
#include "sim_server/transport/bus_factory.hpp"
#include "sim_server/transport/lcm_bus.hpp"
#include "sim_server/transport/lcm_codec.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/test_key.hpp"

namespace tunesim::testing {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

struct Endpoint {
  std::string transport;  // "lcm" or "dds"
  int index = 0;          // distinct per test (ctest -j runs them at once): LCM port 7700 + index, DDS domain 10 + index
  int lcm_port() const { return 7700 + index; }
  int dds_domain() const { return 10 + index; }
  transport::TransportOptions options() const {
    transport::TransportOptions o;
    o.transport = transport;
    o.lcm_url = transport::lcm_url_for_port(lcm_port());
    o.dds_domain = dds_domain();
    o.sign_key = test_key();
    return o;
  }
  std::vector<std::string> server_args() const {
    std::vector<std::string> a = {"--transport", transport, "--key-file", test_key_file()};
    if (transport == "lcm") {
      a.push_back("--lcm-url");
      a.push_back(options().lcm_url);
    } else {
      a.push_back("--dds-domain");
      a.push_back(std::to_string(dds_domain()));
    }
    return a;
  }
};

// The daemon as a child process; killed (SIGKILL) if still running at destruction.
class ServerProcess {
 public:
  ServerProcess(const Endpoint& ep, std::vector<std::string> extra, const std::string& log_path) {
    std::vector<std::string> args = {std::string(TUNESIM_BIN_DIR) + "/tunesim-server"};
    for (auto& a : ep.server_args()) args.push_back(a);
    bool render_given = false;
    for (auto& a : extra) {
      args.push_back(a);
      render_given = render_given || a == "--render";
    }
    if (!render_given) {  // most tests need no renderer
      args.push_back("--render");
      args.push_back("false");
    }
    test::SpawnOptions spawn;
    spawn.stderr_path = log_path;
    std::string error;
    if (!child_.start(args, spawn, &error)) std::fprintf(stderr, "ServerProcess: %s\n", error.c_str());
  }
  ~ServerProcess() {
    if (child_.running()) child_.signal_and_wait(SIGKILL, 10s);
  }
  pid_t pid() const { return child_.pid(); }
  // Sends sig, waits up to timeout; returns the exit status or -1 if still running.
  int signal_and_wait(int sig, std::chrono::milliseconds timeout, std::chrono::milliseconds* took = nullptr) {
    return child_.signal_and_wait(sig, timeout, took);
  }
  bool running() { return child_.running(); }

 private:
  test::ChildProcess child_;
};

// A client as a user's would be: the CLI's Client (its bus, signing, reply and tag checks), with
// the history of everything authentic it receives on the server's channels kept in inboxes, and
// requests and inputs that the test builds itself (ids chosen on purpose: repeats, stale seqs,
// other clients' ids).
class TestClient {
 public:
  explicit TestClient(const Endpoint& ep, std::string instance = std::string(channels::kDefaultInstance),
                      bool insecure = false)
      : instance_(std::move(instance)) {
    cli::CommonOptions o;
    o.transport = ep.transport;
    if (ep.transport == "lcm") o.lcm_url = ep.options().lcm_url;
    o.dds_domain = ep.dds_domain();
    o.instance = instance_;
    o.client_id = "test-" + std::to_string(getpid()) + "-" + std::to_string(ep.index);
    o.key_file = test_key_file();
    o.insecure = insecure;  // for a daemon run with --insecure, which signs nothing
    o.retry_interval_s = 0.25;
    auto c = cli::Client::connect(o);
    if (auto* e = c.if_error()) {
      error_ = e->message;
      return;
    }
    client_ = std::move(*c);
    route<tunesim::state_t>(channels::kState, states_);
    route<tunesim::input_ack_t>(channels::kInputAck, acks_);
    route<tunesim::reply_t>(channels::kReply, replies_);
    route<tunesim::tuning_t>(channels::kTuning, tunings_);
    route<tunesim::status_t>(channels::kStatus, statuses_);
    route<tunesim::events_t>(channels::kEvents, events_);
    route<tunesim::frame_t>(channels::kFrame, frames_);
    client_->set_observer([this](const transport::ReceivedMessage& m) {
      auto it = routes_.find(m.channel);
      if (it != routes_.end()) it->second(m);
    });
  }
  ~TestClient() { client_.reset(); }  // stops the bus before the inboxes go
  const std::string& error() const { return error_; }
  const std::string& client_id() const { return client_->options().client_id; }
  cli::Client& client() { return *client_; }
  transport::Bus& bus() { return client_->bus(); }
  std::string channel(std::string_view name) const { return client_->channel(name); }

  template <class T>
  struct Inbox {
    std::vector<T> items;
  };

  // Waits until pred holds for some message of the inbox (checked on arrival); returns it.
  template <class T>
  std::optional<T> wait_for(Inbox<T>& box, std::function<bool(const T&)> pred, std::chrono::milliseconds timeout,
                            size_t from = 0) {
    std::unique_lock<std::mutex> lock(mutex_);
    const auto deadline = Clock::now() + timeout;
    for (;;) {
      for (size_t i = from; i < box.items.size(); ++i)
        if (pred(box.items[i])) return box.items[i];
      if (cv_.wait_until(lock, deadline) == std::cv_status::timeout) {
        for (size_t i = from; i < box.items.size(); ++i)
          if (pred(box.items[i])) return box.items[i];
        return std::nullopt;
      }
    }
  }
  template <class T>
  size_t count(Inbox<T>& box) {
    std::lock_guard<std::mutex> lock(mutex_);
    return box.items.size();
  }
  template <class T>
  std::vector<T> snapshot(Inbox<T>& box) {
    std::lock_guard<std::mutex> lock(mutex_);
    return box.items;
  }

  tunesim::request_t make_request(int32_t kind) {
    tunesim::request_t r{};
    r.client_id = client_id();
    r.request_id = client_->next_request_id();
    r.kind = kind;
    r.from_tick = -1;
    r.to_tick = -1;
    r.factor = 1.0;
    return r;
  }
  // Sends r as built (resent on silence) until its reply arrives; the error says why none came.
  Result<tunesim::reply_t> request(const tunesim::request_t& r, std::chrono::milliseconds timeout = 8000ms) {
    if (r.client_id == client_id()) return client_->send_request(r, seconds(timeout));
    // Another client's id (a test of hostile ids): no real client sends one, so the Client does
    // not await its reply; published signed on the Client's bus and looked for in the inbox.
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
      (void)transport::publish_message(bus(), channel(channels::kRequest), r);
      auto rep = wait_for<tunesim::reply_t>(
          replies_, [&](const tunesim::reply_t& x) { return x.client_id == r.client_id && x.request_id == r.request_id; },
          250ms);
      if (rep) return *rep;
    }
    return tunesim::error("no reply to request " + std::to_string(r.request_id) + " of client '" + r.client_id +
                          "' within " + std::to_string(timeout.count()) + " ms");
  }
  Result<tunesim::reply_t> simple(int32_t kind) { return request(make_request(kind)); }
  // Waits until the server answers (discovery done on DDS).
  bool wait_ready(std::chrono::milliseconds timeout = 10000ms) {
    return request(make_request(tunesim::request_t::GET_STATUS), timeout).ok();
  }

  tunesim::input_t make_input() {
    tunesim::input_t in{};
    in.client_id = client_id();
    in.seq = client_->next_seq();
    return in;
  }
  // Publishes in as built, once; its acknowledgement arrives in acks_ (wait_ack). A publish
  // failure fails the test (a test that sends expects its message to leave).
  void send_input(const tunesim::input_t& in) {
    auto sent = client_->send_input_message(in, false);
    EXPECT_TRUE(sent.ok()) << sent.error().message;
  }
  std::optional<tunesim::input_ack_t> wait_ack(int64_t seq, std::chrono::milliseconds timeout = 3000ms) {
    return wait_for<tunesim::input_ack_t>(
        acks_, [&](const tunesim::input_ack_t& a) { return a.client_id == client_id() && a.seq == seq; }, timeout);
  }
  std::optional<tunesim::status_t> status() {
    auto rep = simple(tunesim::request_t::GET_STATUS);
    if (!rep || !rep->ok) return std::nullopt;
    // The payload is JSON; STATUS itself comes at 1 Hz. Use the next STATUS message for typed fields.
    const size_t n = count(statuses_);
    return wait_for<tunesim::status_t>(statuses_, [](const tunesim::status_t&) { return true; }, 2500ms, n);
  }

  Inbox<tunesim::state_t> states_;
  Inbox<tunesim::input_ack_t> acks_;
  Inbox<tunesim::reply_t> replies_;
  Inbox<tunesim::tuning_t> tunings_;
  Inbox<tunesim::status_t> statuses_;
  Inbox<tunesim::events_t> events_;
  Inbox<tunesim::frame_t> frames_;

 private:
  static double seconds(std::chrono::milliseconds t) { return std::chrono::duration<double>(t).count(); }
  template <class T>
  void route(std::string_view name, Inbox<T>& box) {
    routes_[client_->channel(name)] = [this, &box](const transport::ReceivedMessage& m) {
      T msg;
      if (!transport::decode_message(m, msg)) return;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (box.items.size() > 200000) box.items.erase(box.items.begin(), box.items.begin() + 100000);
        box.items.push_back(std::move(msg));
      }
      cv_.notify_all();
    };
  }

  std::string instance_;
  std::map<std::string, std::function<void(const transport::ReceivedMessage&)>, std::less<>> routes_;  // by channel
  std::mutex mutex_;
  std::condition_variable cv_;
  std::string error_;
  std::unique_ptr<cli::Client> client_;  // last: destroyed (bus stopped) first
};

}  // namespace tunesim::testing
