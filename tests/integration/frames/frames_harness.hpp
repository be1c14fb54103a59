#pragma once
// The real tunesim-server as a child process on its own LCM port (7900 + index) or DDS domain
// (60 + index), with the renderer on, and a client that fetches frames the way a user's does:
// through the CLI's own Client (FRAME_REQUEST, then the FRAME with its (client_id, request_id),
// crc32 and size checked, retried when lost; REQUEST / REPLY likewise), keeping the STATE of
// each tick and every STATUS that Client receives (its observer) for the tests to look at.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <tunesim/frame_request_t.hpp>
#include <tunesim/frame_t.hpp>
#include <tunesim/reply_t.hpp>
#include <tunesim/request_t.hpp>
#include <tunesim/state_t.hpp>
#include <tunesim/status_t.hpp>

#include "clients/cli/client.hpp"
#include "msgs/channels.hpp"
#include "sim_server/transport/bus_factory.hpp"
#include "sim_server/transport/lcm_codec.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/test_key.hpp"

namespace tunesim::frames_test {

using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

struct Endpoint {
  std::string transport = "lcm";
  int index = 0;  // [0, 9]
  std::string lcm_url() const {
    return "udpm://239.255.76.67:" + std::to_string(7900 + index) + "?ttl=0&recv_buf_size=4194304";
  }
};

class ServerProcess {
 public:
  ServerProcess(const Endpoint& ep, const std::vector<std::string>& extra, const std::string& log_path) {
    std::vector<std::string> args = {std::string(TUNESIM_BIN_DIR) + "/tunesim-server", "--transport", ep.transport,
                                     "--key-file", testing::test_key_file()};
    if (ep.transport == "lcm") {
      args.push_back("--lcm-url");
      args.push_back(ep.lcm_url());
    } else {
      args.push_back("--dds-domain");
      args.push_back(std::to_string(60 + ep.index));
    }
    for (const auto& a : extra) args.push_back(a);
    test::SpawnOptions spawn;
    spawn.stderr_path = log_path;
    std::string error;
    if (!child_.start(args, spawn, &error)) std::fprintf(stderr, "ServerProcess: %s\n", error.c_str());
  }
  pid_t pid() const { return child_.pid(); }

 private:
  test::ChildProcess child_;  // SIGTERM at destruction, SIGKILL 3 s later
};

using FetchedFrame = cli::FrameResult;

class FrameClient {
 public:
  explicit FrameClient(const Endpoint& ep, const std::string& client_id) {
    cli::CommonOptions o;
    o.transport = ep.transport;
    o.lcm_url = ep.lcm_url();
    o.dds_domain = 60 + ep.index;
    o.key_file = testing::test_key_file();
    o.client_id = client_id;
    // First resend after 1 s, as this harness did before: a frame can take that long to render
    // on a loaded machine, and every resend of a frame request takes a slot of the frame queue.
    o.retry_interval_s = 1.0;
    std::string err = cli::finish_common_options(o).message();
    if (err.empty()) {
      auto c = cli::Client::connect(o);
      if (auto* e = c.if_error()) err = e->message;
      else client_ = std::move(*c);
    }
    if (!client_) {
      error_ = err;
      return;
    }
    // STATE and STATUS for the tests' history: every authentic one the Client receives.
    const std::string state_ch = client_->channel(channels::kState), status_ch = client_->channel(channels::kStatus);
    client_->set_observer([this, state_ch, status_ch](const transport::ReceivedMessage& m) {
      if (m.channel == state_ch) {
        tunesim::state_t s;
        if (!transport::decode_message(m, s)) return;
        std::lock_guard<std::mutex> lock(mutex_);
        states_[s.tick] = s;
        if (states_.size() > 4000) states_.erase(states_.begin());
      } else if (m.channel == status_ch) {
        tunesim::status_t s;
        if (!transport::decode_message(m, s)) return;
        std::lock_guard<std::mutex> lock(mutex_);
        statuses_.push_back(s);
      } else {
        return;
      }
      cv_.notify_all();
    });
  }
  ~FrameClient() { client_.reset(); }  // stops the bus before the history goes
  const std::string& error() const { return error_; }

  static tunesim::frame_request_t chase(int width = 640, int height = 360) {
    tunesim::frame_request_t r{};
    r.width = width;
    r.height = height;
    r.camera = tunesim::frame_request_t::CAMERA_CHASE;
    r.format = tunesim::frame_request_t::FORMAT_PNG;
    r.eye_m[2] = 10;
    r.hud = false;
    return r;
  }

  // Client::fetch_frame: sends r (with the client's id and a fresh request id) until a FRAME for
  // it passes the crc / size check, or timeout. Error replies are returned as they are.
  Result<FetchedFrame> fetch(const tunesim::frame_request_t& r, std::chrono::milliseconds timeout = 10000ms) {
    return client_->fetch_frame(r, std::chrono::duration<double>(timeout).count());
  }

  // Client::request: sends a request until its reply arrives.
  Result<cli::ReplyResult> request(cli::RequestKind kind, int64_t count = 0,
                                   std::chrono::milliseconds timeout = 8000ms) {
    cli::RequestSpec r;
    r.kind = kind;
    r.count = count;
    return client_->request(r, std::chrono::duration<double>(timeout).count());
  }

  std::optional<tunesim::state_t> state_at(int64_t tick, std::chrono::milliseconds timeout = 3000ms) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (cv_.wait_for(lock, timeout, [&] { return states_.count(tick) > 0; })) return states_[tick];
    return std::nullopt;
  }
  std::optional<tunesim::state_t> latest_state(std::chrono::milliseconds timeout = 3000ms) {
    std::unique_lock<std::mutex> lock(mutex_);
    if (cv_.wait_for(lock, timeout, [&] { return !states_.empty(); })) return states_.rbegin()->second;
    return std::nullopt;
  }
  // The next STATUS published after this call.
  std::optional<tunesim::status_t> next_status(std::chrono::milliseconds timeout = 3000ms) {
    std::unique_lock<std::mutex> lock(mutex_);
    const size_t n = statuses_.size();
    if (cv_.wait_for(lock, timeout, [&] { return statuses_.size() > n; })) return statuses_.back();
    return std::nullopt;
  }
  // Waits until the server answers a GET_STATUS request (started and subscribed).
  bool wait_ready() { return request(cli::RequestKind::GetStatus, 0, 15000ms).ok(); }

 private:
  std::string error_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::map<int64_t, tunesim::state_t> states_;
  std::vector<tunesim::status_t> statuses_;
  std::unique_ptr<cli::Client> client_;  // requests and frames as the tunesim CLI sends them; last
};

}  // namespace tunesim::frames_test
