// tunesim record, end to end: the real daemon on its own LCM port, the real `tunesim record`
// process, an input sent by the real `tunesim input` while it records; the file read back with
// the Python `mcap` package (read_mcap.py).
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "tests/integration/mcap/mcap_test_support.hpp"
#include "tests/integration/server/server_harness.hpp"
#include "tests/unit/replay/replay_test_support.hpp"

namespace tunesim::test {
namespace {

using json = nlohmann::json;
using testing::Endpoint;

std::string cli(const Endpoint& ep) {
  return std::string(TUNESIM_BIN_DIR) + "/tunesim --lcm-url " + ep.options().lcm_url + " --key-file " +
         testing::test_key_file() + " ";
}

TEST(McapRecord, LiveDaemonGivesStateAtItsRateWithSimTimeStamps) {
  const Endpoint ep{"lcm", 290};
  testing::ServerProcess server(ep, {}, temp_path("record_server.log"));
  testing::TestClient watcher(ep);
  ASSERT_EQ(watcher.error(), "");
  ASSERT_TRUE(watcher.wait_for<tunesim::state_t>(watcher.states_, [](const auto&) { return true; },
                                                 std::chrono::milliseconds(15000)))
      << "daemon did not start";

  const std::string out = temp_path("record_live.mcap");
  ::unlink(out.c_str());
  std::pair<int, std::string> rec;
  std::thread recorder([&] { rec = run_command(split_words(cli(ep) + "record -o " + out + " --duration 2 --json")); });
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  const auto [in_code, in_text] = run_command(split_words(cli(ep) + "input --throttle 0.4 --steer 0.1"), true);
  recorder.join();
  EXPECT_EQ(in_code, 0) << in_text;
  ASSERT_EQ(rec.first, 0) << rec.second;
  const json summary = json::parse(rec.second);

  const json py = read_with_python(out, {"TUNESIM/sim/STATE"});
  ASSERT_TRUE(py.is_object());
  const json& st = py["channels"]["TUNESIM/sim/STATE"];
  ASSERT_TRUE(st.is_object()) << py;
  EXPECT_EQ(st["schema"], "tunesim.state_t");
  EXPECT_EQ(st["invalid"], 0) << st["first_error"];
  EXPECT_EQ(st["count"], summary["messages"]["STATE"]);
  // The daemon's default: 100 Hz of simulated time at real-time speed, for 2 s of wall time
  // (bounds leave room for start-up of the recorder and a loaded machine).
  EXPECT_GE(st["count"].get<int>(), 100);
  EXPECT_LE(st["count"].get<int>(), 230);
  const json& states = py["dump"]["TUNESIM/sim/STATE"];
  int64_t previous = -1;
  size_t steps_of_10 = 0;
  for (const json& s : states) {
    const int64_t tick = s["message"]["tick"].get<int64_t>();
    EXPECT_EQ(s["log_time"].get<int64_t>(), tick * 1000000) << "sim time of tick " << tick;
    if (previous >= 0) {
      EXPECT_GT(tick, previous) << "sim-time stamps ascend";
      EXPECT_EQ((tick - previous) % 10, 0) << "STATE every 10 ticks";
      steps_of_10 += tick - previous == 10;
    }
    previous = tick;
  }
  EXPECT_GE(steps_of_10 * 10, states.size() * 9) << "at most 1 in 10 STATE lost on loopback";

  const json& in = py["channels"]["TUNESIM/sim/INPUT"];
  ASSERT_TRUE(in.is_object()) << "the input sent while recording";
  EXPECT_GE(in["count"].get<int>(), 1);
  EXPECT_EQ(in["invalid"], 0) << in["first_error"];
  if (!HasFailure()) ::unlink(out.c_str());
}

TEST(McapRecord, BadOptionsNameTheValueAndTheRange) {
  const Endpoint ep{"lcm", 291};
  const std::string out = temp_path("record_bad.mcap");
  ::unlink(out.c_str());
  struct Case {
    std::string args, expected;
  };
  const std::vector<Case> cases = {
      {"record -o " + out + " --duration 0", "duration = 0 is not allowed: must be in (0, 86400] s"},
      {"record -o " + out + " --duration nan", "duration = nan is not allowed: must be in (0, 86400] s"},
      {"record -o " + out + " --duration 100000", "duration = 100000 is not allowed: must be in (0, 86400] s"},
      {"record -o " + out + " --channels STATE,BOGUS", "channels: 'BOGUS' is not one of"},
      {"record -o /nonexistent/dir/x.mcap --duration 1", "output = '/nonexistent/dir/x.mcap': cannot create"},
  };
  for (const Case& c : cases) {
    const auto [code, text] = run_command(split_words(cli(ep) + c.args), true);
    EXPECT_EQ(code, 2) << c.args << ": " << text;
    EXPECT_NE(text.find(c.expected), std::string::npos) << c.args << ": " << text;
    EXPECT_NE(::access(out.c_str(), F_OK), 0);
  }
  // No daemon: the file is still a valid (empty) MCAP, and the exit status says timeout.
  const auto [code, text] = run_command(split_words(cli(ep) + "record -o " + out + " --duration 0.5"), true);
  EXPECT_EQ(code, 3) << text;
  EXPECT_NE(text.find("no STATE on TUNESIM/sim/STATE"), std::string::npos) << text;
  const json py = read_with_python(out);
  ASSERT_TRUE(py.is_object());
  EXPECT_EQ(py["summary_message_count"], 0);
  ::unlink(out.c_str());
}

}  // namespace
}  // namespace tunesim::test
