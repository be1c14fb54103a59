#pragma once
// GoogleTest fixture: one daemon + one client per test, parameterised by transport.
#include <gtest/gtest.h>

#include <cmath>

#include "server_harness.hpp"

namespace tunesim::testing {

class ServerTest : public ::testing::TestWithParam<std::string> {
 protected:
  // index: distinct per test (port / domain); keep in [0, 17].
  void Start(int index, std::vector<std::string> extra = {}) {
    ep_.transport = GetParam();
    ep_.index = index;
    const std::string log = "/tmp/tunesim-server-test-" + ep_.transport + "-" + std::to_string(index) + ".log";
    server_ = std::make_unique<ServerProcess>(ep_, extra, log);
    client_ = std::make_unique<TestClient>(ep_);
    ASSERT_EQ(client_->error(), "");
    ASSERT_TRUE(client_->wait_ready()) << "server did not answer GET_STATUS; see " << log;
  }
  void TearDown() override {
    client_.reset();
    server_.reset();
  }
  TestClient& c() { return *client_; }

  tunesim::reply_t Request(tunesim::request_t r) {
    auto rep = c().request(r);
    EXPECT_TRUE(rep) << "no reply to request kind " << r.kind << ": " << rep.error().message;
    return rep ? *rep : tunesim::reply_t{};
  }
  tunesim::reply_t Simple(int32_t kind) { return Request(c().make_request(kind)); }
  tunesim::reply_t Step(int64_t n) {
    auto r = c().make_request(tunesim::request_t::STEP);
    r.count = n;
    return Request(r);
  }
  // The newest STATE with tick >= t.
  std::optional<tunesim::state_t> StateAt(int64_t tick, std::chrono::milliseconds timeout = 3000ms) {
    return c().wait_for<tunesim::state_t>(c().states_, [&](const tunesim::state_t& s) { return s.tick == tick; },
                                          timeout);
  }
  // The first STATE that arrives after this call (a paused server repeats its STATE once a
  // second): proof that the server went on publishing since, and what it says now.
  std::optional<tunesim::state_t> NextState(std::chrono::milliseconds timeout = 3000ms) {
    const size_t seen = c().count(c().states_);
    return c().wait_for<tunesim::state_t>(c().states_, [](const tunesim::state_t&) { return true; }, timeout, seen);
  }
  std::optional<tunesim::state_t> LatestState() {
    auto v = c().snapshot(c().states_);
    if (v.empty()) return std::nullopt;
    return v.back();
  }

  Endpoint ep_;
  std::unique_ptr<ServerProcess> server_;
  std::unique_ptr<TestClient> client_;
};

inline std::string TransportName(const ::testing::TestParamInfo<std::string>& info) { return info.param; }

}  // namespace tunesim::testing
