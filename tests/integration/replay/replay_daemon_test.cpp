// Replay files across real processes: a file written by one tunesim-server verifies with
// tunesim-replay (another process) and replays in a second tunesim-server, reaching the
// recorded STATE bit for bit without a DESYNC. LCM ports 7950-7951.
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../server/server_fixture.hpp"
#include "files_support.hpp"
#include "tests/support/child_process.hpp"

namespace tunesim::testing {
namespace {

using R = tunesim::request_t;
using json = nlohmann::json;

// Runs argv (no shell); the exit status and stdout.
std::pair<int, std::string> run_command(const std::vector<std::string>& argv) {
  const test::ProcessResult r = test::run_process(argv);
  return {r.exit_code, r.out};
}

class ReplayDaemonTest : public ServerTest {};

TEST_P(ReplayDaemonTest, FileFromOneServerVerifiesOfflineAndReplaysInAnother) {
  TempDir data;
  Start(250, {"--paused", "--data-dir", data.path()});  // LCM port 7950
  auto drive = [&](double throttle, double steer, int64_t ticks) {
    auto in = c().make_input();
    in.value_mask = tunesim::input_t::THROTTLE | tunesim::input_t::STEER;
    in.throttle = throttle;
    in.steer = steer;
    c().send_input(in);
    ASSERT_TRUE(c().wait_ack(in.seq));
    ASSERT_TRUE(Step(ticks).ok);
  };
  drive(0.8, 0.25, 1200);
  drive(0.3, -0.4, 900);
  drive(1.0, 0.0, 900);
  auto recorded = StateAt(3000, 8000ms);
  ASSERT_TRUE(recorded);

  const std::string path = data / "session.tsr";
  auto save = c().make_request(R::SAVE);
  save.text = "session.tsr";
  auto saved = Request(save);
  ASSERT_TRUE(saved.ok) << saved.error;

  // Offline, in another process.
  const std::string tool = std::string(TUNESIM_BIN_DIR) + "/tunesim-replay";
  auto [code, out] = run_command({tool, "verify", path, "--json"});
  ASSERT_EQ(code, 0) << out;
  const json v = json::parse(out);
  EXPECT_TRUE(v["ok"].get<bool>());
  EXPECT_EQ(v["to_tick"].get<uint64_t>(), 3000u);
  EXPECT_EQ(v["snapshots_compared"].get<uint64_t>(), 31u);
  auto [bad_code, bad_out] = run_command({tool, "verify", path, "--json", "--inject-desync", "1234:wheels.fl.spin_rad_per_s"});
  EXPECT_EQ(bad_code, 1) << bad_out;
  const json d = json::parse(bad_out);
  EXPECT_EQ(d["desync"]["first_diverging_tick"].get<uint64_t>(), 1234u);
  EXPECT_EQ(d["desync"]["components"][0], "wheels");
  EXPECT_EQ(d["desync"]["fields"][0]["field"], "fl.spin_rad_per_s");

  // A second daemon loads the file and replays it to the end.
  Endpoint ep2;
  ep2.transport = "lcm";
  ep2.index = 251;  // LCM port 7951
  ServerProcess server2(ep2, {"--paused", "--data-dir", data.path()}, "/tmp/tunesim-replay-daemon-test-2.log");
  TestClient c2(ep2);
  ASSERT_EQ(c2.error(), "");
  ASSERT_TRUE(c2.wait_ready());
  auto load = c2.make_request(R::LOAD);
  load.text = "session.tsr";
  auto loaded = c2.request(load);
  ASSERT_TRUE(loaded && loaded->ok) << (loaded ? loaded->error : "no reply");
  // Same build: no warning, and no empty "warning" field (the CLI would print an empty line).
  EXPECT_FALSE(json::parse(loaded->payload_json).contains("warning")) << loaded->payload_json;
  auto replay = c2.make_request(R::REPLAY);
  replay.from_tick = 0;
  replay.to_tick = -1;
  auto rep = c2.request(replay);
  ASSERT_TRUE(rep && rep->ok) << (rep ? rep->error : "no reply");
  auto end = c2.wait_for<tunesim::state_t>(
      c2.states_, [](const auto& s) { return s.tick == 3000 && s.replay_mode == 2 && s.paused; }, 20000ms);
  ASSERT_TRUE(end);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(end->position_m[i], recorded->position_m[i]) << i;
    EXPECT_EQ(end->velocity_m_per_s[i], recorded->velocity_m_per_s[i]) << i;
  }
  for (const auto& ev : c2.snapshot(c2.events_))
    for (const auto& e : ev.events) EXPECT_NE(e.name, "DESYNC") << e.text;
  auto hist = c2.request(c2.make_request(R::HISTORY));
  ASSERT_TRUE(hist && hist->ok);
  EXPECT_EQ(json::parse(hist->payload_json)["snapshots_compared"].get<uint64_t>(), 30u);
}

INSTANTIATE_TEST_SUITE_P(Lcm, ReplayDaemonTest, ::testing::Values("lcm"), TransportName);

}  // namespace
}  // namespace tunesim::testing

namespace tunesim::testing {
namespace {

// kill -9 of a recording daemon leaves a journal that loads and verifies. Runs when the daemon
// has a --journal FILE option (ReplayConfig::journal_path); skipped otherwise.
class JournalDaemonTest : public ServerTest {};

TEST_P(JournalDaemonTest, KillMinus9LeavesAVerifiableJournal) {
  const std::string server = std::string(TUNESIM_BIN_DIR) + "/tunesim-server";
  auto [help_code, help] = run_command({server, "--help"});
  if (help.find("--journal") == std::string::npos) GTEST_SKIP() << "tunesim-server has no --journal option";
  const std::string journal = "/tmp/tunesim-replay-daemon-journal-" + std::to_string(::getpid()) + ".tsj";
  std::remove(journal.c_str());
  Start(252, {"--journal", journal});  // LCM port 7952, running in real time
  auto in = c().make_input();
  in.value_mask = tunesim::input_t::THROTTLE | tunesim::input_t::STEER;
  in.throttle = 0.6;
  in.steer = 0.3;
  c().send_input(in);
  ASSERT_TRUE(c().wait_ack(in.seq));
  ASSERT_TRUE(c().wait_for<tunesim::state_t>(c().states_, [](const auto& s) { return s.tick >= 2500; }, 10000ms));
  ASSERT_EQ(server_->signal_and_wait(SIGKILL, 3000ms), 128 + SIGKILL);
  auto [code, out] = run_command({std::string(TUNESIM_BIN_DIR) + "/tunesim-replay", "verify", journal, "--json"});
  ASSERT_EQ(code, 0) << out;
  const json v = json::parse(out);
  EXPECT_TRUE(v["journal"].get<bool>());
  EXPECT_GE(v["to_tick"].get<uint64_t>(), 2000u);  // flushed at least every 100 ms
  std::remove(journal.c_str());
}

INSTANTIATE_TEST_SUITE_P(Lcm, JournalDaemonTest, ::testing::Values("lcm"), TransportName);

}  // namespace
}  // namespace tunesim::testing
