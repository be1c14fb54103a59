#pragma once
// The real tunesim-server as a child process on its own LCM port (7900 + index) or DDS domain
// (60 + index), with the renderer on, and a client that fetches frames the way a user's would:
// FRAME_REQUEST, then the FRAME with its (client_id, request_id), crc32 and size checked, retried
// when lost. Also REQUEST / REPLY and the latest STATE / STATUS.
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

#include "msgs/channels.hpp"
#include "sim_server/transport/bus_factory.hpp"
#include "sim_server/transport/lcm_codec.hpp"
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
  transport::TransportOptions options() const {
    transport::TransportOptions o;
    o.transport = transport;
    o.lcm_url = lcm_url();
    o.dds_domain = 60 + index;
    o.sign_key = testing::test_key();
    return o;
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
    pid_ = fork();
    if (pid_ == 0) {
      if (FILE* log = std::fopen(log_path.c_str(), "w")) dup2(fileno(log), STDERR_FILENO);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
  }
  ~ServerProcess() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    for (int i = 0; i < 300; ++i) {
      int st = 0;
      if (waitpid(pid_, &st, WNOHANG) == pid_) return;
      std::this_thread::sleep_for(10ms);
    }
    kill(pid_, SIGKILL);
    int st = 0;
    waitpid(pid_, &st, 0);
  }

 private:
  pid_t pid_ = -1;
};

struct FetchedFrame {
  tunesim::frame_t frame;
  double latency_ms = 0;  // request sent -> reply decoded (last attempt)
  int attempts = 0;
};

class FrameClient {
 public:
  explicit FrameClient(const Endpoint& ep, const std::string& client_id) : client_id_(client_id) {
    std::string err;
    bus_ = transport::make_bus(ep.options(), &err);
    if (!bus_) {
      error_ = err;
      return;
    }
    bus_->subscribe(ch(channels::kFrame), [this](const transport::ReceivedMessage& m) {
      tunesim::frame_t f;
      if (!transport::decode_message(m, f) || f.client_id != client_id_) return;
      std::lock_guard<std::mutex> lock(mutex_);
      frames_[f.request_id] = {std::move(f), m.receive_time_ns};
      cv_.notify_all();
    });
    bus_->subscribe(ch(channels::kReply), [this](const transport::ReceivedMessage& m) {
      tunesim::reply_t r;
      if (!transport::decode_message(m, r) || r.client_id != client_id_) return;
      std::lock_guard<std::mutex> lock(mutex_);
      replies_[r.request_id] = r;
      cv_.notify_all();
    });
    bus_->subscribe(ch(channels::kState), [this](const transport::ReceivedMessage& m) {
      tunesim::state_t s;
      if (!transport::decode_message(m, s)) return;
      std::lock_guard<std::mutex> lock(mutex_);
      states_[s.tick] = s;
      if (states_.size() > 4000) states_.erase(states_.begin());
      cv_.notify_all();
    });
    bus_->subscribe(ch(channels::kStatus), [this](const transport::ReceivedMessage& m) {
      tunesim::status_t s;
      if (!transport::decode_message(m, s)) return;
      std::lock_guard<std::mutex> lock(mutex_);
      statuses_.push_back(s);
      cv_.notify_all();
    });
    error_ = bus_->start();
  }
  ~FrameClient() {
    if (bus_) bus_->stop();
  }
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

  // Sends r (with our client id and a fresh request id) until a FRAME for it passes the
  // crc / size check, or timeout. Error replies are returned as they are.
  std::optional<FetchedFrame> fetch(tunesim::frame_request_t r, std::chrono::milliseconds timeout = 10000ms,
                                    std::chrono::milliseconds retry_after = 1000ms) {
    r.client_id = client_id_;
    r.request_id = next_request_id_++;
    FetchedFrame out;
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
      ++out.attempts;
      const int64_t sent_ns = transport::monotonic_ns();
      transport::publish_message(*bus_, ch(channels::kFrameRequest), r);
      std::unique_lock<std::mutex> lock(mutex_);
      const auto attempt_deadline = std::min(deadline, Clock::now() + retry_after);
      while (Clock::now() < attempt_deadline) {
        auto it = frames_.find(r.request_id);
        if (it != frames_.end()) {
          auto [f, received_ns] = std::move(it->second);
          frames_.erase(it);
          if (!f.ok) {
            out.frame = std::move(f);
            out.latency_ms = (received_ns - sent_ns) / 1e6;
            return out;
          }
          const uint32_t crc = static_cast<uint32_t>(::crc32(0L, f.data.data(), static_cast<uInt>(f.data.size())));
          if (f.size == static_cast<int32_t>(f.data.size()) && static_cast<int64_t>(crc) == f.crc32) {
            out.frame = std::move(f);
            out.latency_ms = (transport::monotonic_ns() - sent_ns) / 1e6;
            return out;
          }
          break;  // corrupt: ask again
        }
        cv_.wait_until(lock, attempt_deadline);
      }
    }
    return std::nullopt;
  }

  // Sends a request until its reply arrives.
  std::optional<tunesim::reply_t> request(int32_t kind, int64_t count = 0, std::chrono::milliseconds timeout = 8000ms) {
    tunesim::request_t r{};
    r.client_id = client_id_;
    r.request_id = next_request_id_++;
    r.kind = kind;
    r.count = count;
    r.from_tick = -1;
    r.to_tick = -1;
    r.factor = 1.0;
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
      transport::publish_message(*bus_, ch(channels::kRequest), r);
      std::unique_lock<std::mutex> lock(mutex_);
      if (cv_.wait_for(lock, 250ms, [&] { return replies_.count(r.request_id) > 0; })) return replies_[r.request_id];
    }
    return std::nullopt;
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
  bool wait_ready() { return request(tunesim::request_t::GET_STATUS, 0, 15000ms).has_value(); }

 private:
  std::string ch(std::string_view name) const { return channels::name(channels::kDefaultInstance, name); }

  std::string client_id_;
  std::unique_ptr<transport::Bus> bus_;
  std::string error_;
  int64_t next_request_id_ = 1;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::map<int64_t, std::pair<tunesim::frame_t, int64_t>> frames_;
  std::map<int64_t, tunesim::reply_t> replies_;
  std::map<int64_t, tunesim::state_t> states_;
  std::vector<tunesim::status_t> statuses_;
};

}  // namespace tunesim::frames_test
