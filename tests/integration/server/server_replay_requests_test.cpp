// Replay requests through the real daemon: HISTORY reports the recording, SAVE writes a file,
// REVERT + REPLAY re-simulate with every snapshot CRC matching, an injected desync is
// published as a DESYNC event naming the tick and component, TAKEOVER goes live again.
#include <nlohmann/json.hpp>

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <thread>

#include "server_fixture.hpp"

namespace tunesim::testing {
namespace {

using R = tunesim::request_t;

class ReplayRequestTest : public ServerTest {};

// A fresh data directory for one test (left in /tmp for inspection after a failure).
std::string fresh_data_dir() {
  char tmpl[] = "/tmp/tunesim-server-test-data-XXXXXX";
  const char* p = ::mkdtemp(tmpl);
  return p ? p : "/tmp";
}

TEST_P(ReplayRequestTest, RecordSaveRevertReplayTakeover) {
  const std::string data = fresh_data_dir();
  Start(10, {"--paused", "--data-dir", data});
  auto in = c().make_input();
  in.value_mask = tunesim::input_t::THROTTLE | tunesim::input_t::STEER;
  in.throttle = 0.8;
  in.steer = 0.2;
  c().send_input(in);
  ASSERT_TRUE(c().wait_ack(in.seq));
  ASSERT_TRUE(Step(600).ok);

  auto hist = Simple(R::HISTORY);
  ASSERT_TRUE(hist.ok) << hist.error;
  auto h = nlohmann::json::parse(hist.payload_json);
  EXPECT_TRUE(h["has_history"].get<bool>());
  EXPECT_EQ(h["last_tick"].get<int64_t>(), 600);
  EXPECT_GE(h["snapshot_count"].get<int64_t>(), 6);

  const std::string path = data + "/replay-" + GetParam() + ".tsr";
  auto save = c().make_request(R::SAVE);
  save.text = "replay-" + GetParam() + ".tsr";
  auto saved = Request(save);
  ASSERT_TRUE(saved.ok) << saved.error;
  EXPECT_TRUE(std::ifstream(path).good());
  std::remove(path.c_str());

  auto recorded = StateAt(600);
  ASSERT_TRUE(recorded);
  auto replay = c().make_request(R::REPLAY);
  replay.from_tick = 0;
  replay.to_tick = 600;
  auto rep = Request(replay);
  ASSERT_TRUE(rep.ok) << rep.error;
  // The replay pauses at its end; the state there equals the recorded one bit for bit.
  const size_t from = c().count(c().states_);
  auto end = c().wait_for<tunesim::state_t>(
      c().states_, [](const auto& s) { return s.tick == 600 && s.replay_mode == 2 && s.paused; }, 8000ms, from);
  ASSERT_TRUE(end);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(end->position_m[i], recorded->position_m[i]);
  for (const auto& ev : c().snapshot(c().events_))
    for (const auto& e : ev.events) EXPECT_NE(e.name, "DESYNC") << e.text;

  auto take = Simple(R::TAKEOVER);
  ASSERT_TRUE(take.ok) << take.error;
  EXPECT_EQ(nlohmann::json::parse(take.payload_json)["history"]["mode"], "recording");
  auto bad = c().make_request(R::LOAD);
  bad.text = "nonexistent.tsr";
  auto loaded = Request(bad);
  EXPECT_FALSE(loaded.ok);
  EXPECT_NE(loaded.error.find("'nonexistent.tsr': no such file in the data directory"), std::string::npos) << loaded.error;
  ::rmdir(data.c_str());
}

TEST_P(ReplayRequestTest, InjectedDesyncIsPublished) {
  Start(11, {"--paused", "--inject-desync", "250:chassis.velocity_m_per_s.x"});
  auto in = c().make_input();
  in.value_mask = tunesim::input_t::THROTTLE;
  in.throttle = 1.0;
  c().send_input(in);
  ASSERT_TRUE(c().wait_ack(in.seq));
  ASSERT_TRUE(Step(500).ok);
  auto replay = c().make_request(R::REPLAY);
  replay.from_tick = 0;
  ASSERT_TRUE(Request(replay).ok);
  auto ev = c().wait_for<tunesim::events_t>(
      c().events_,
      [](const auto& e) {
        for (auto& x : e.events)
          if (x.name == "DESYNC") return true;
        return false;
      },
      8000ms);
  ASSERT_TRUE(ev) << "no DESYNC event";
  for (auto& x : ev->events)
    if (x.name == "DESYNC") {
      auto j = nlohmann::json::parse(x.text);
      EXPECT_EQ(j["tick"].get<int64_t>(), 250) << x.text;  // perturbed right after tick 250
      EXPECT_EQ(j["component"], "chassis") << x.text;
    }
}

// A LOAD of a path (not a plain name in the data directory) is refused at once (no sim-thread stall, no
// memory blow-up), and a client id with non-ASCII bytes neither crashes STATUS nor TUNING.
TEST_P(ReplayRequestTest, HostileLoadPathsAndClientIdsAreRefusedAndTheServerKeepsRunning) {
  const std::string data = fresh_data_dir();
  Start(14, {"--paused", "--data-dir", data});
  for (const char* path : {"/dev/zero", "/tmp", "/nonexistent/file.tsr", "../../dev/zero"}) {
    auto load = c().make_request(R::LOAD);
    load.text = path;
    auto r = Request(load);
    EXPECT_FALSE(r.ok) << path;
    EXPECT_NE(r.error.find(path), std::string::npos) << r.error;
  }
  auto in = c().make_input();
  in.client_id = "bad\xff\xfeid";
  in.value_mask = tunesim::input_t::THROTTLE;
  in.throttle = 0.5;
  c().send_input(in);
  auto values = c().make_request(R::SET_TUNING_VALUES);
  values.client_id = "bad\xffid";
  values.text = "suspension.damping_factor=0.6";
  (void)c().request(values, 1000ms);  // answered with an error for the bad client id, or not at all
  std::this_thread::sleep_for(300ms);
  auto status = Simple(R::GET_STATUS);
  ASSERT_TRUE(status.ok) << status.error;
  EXPECT_TRUE(nlohmann::json::accept(status.payload_json)) << status.payload_json;
  auto tuning = Simple(R::GET_TUNING);
  ASSERT_TRUE(tuning.ok) << tuning.error;
  EXPECT_TRUE(Step(5).ok);
  ::rmdir(data.c_str());
}

INSTANTIATE_TEST_SUITE_P(Transports, ReplayRequestTest, ::testing::Values("lcm", "dds"), TransportName);

}  // namespace
}  // namespace tunesim::testing
