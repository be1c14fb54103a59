// The stock LCM tools work on our traffic: lcm-logger records a live session (every STATE in
// the log decodes with our schemas), lcm-logplayer plays it back onto another LCM network
// where `tunesim spy` sees it, and the types jar for lcm-spy holds every message class.
// (lcm-logger 1.3.1 lists a short -l option but does not accept it: use --lcm-url=URL.)
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <map>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "msgs/channels.hpp"
#include "msgs/lcm_schema.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/test_key.hpp"

namespace tunesim::test {
namespace {

const std::string kBin = TUNESIM_BIN_DIR;
const std::string kSrc = TUNESIM_SOURCE_DIR;

std::string url(int port) { return "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0&recv_buf_size=2097152"; }

struct LogEvent {
  int64_t event_number = 0, timestamp_us = 0;
  std::string channel;
  std::string data;
};

uint64_t be(const std::string& s, size_t pos, int n) {
  uint64_t v = 0;
  for (int i = 0; i < n; ++i) v = (v << 8) | static_cast<uint8_t>(s[pos + i]);
  return v;
}

// LCM log file: per event sync 0xEDA1DA01, int64 event number, int64 timestamp (us), int32
// channel length, int32 data length, channel, data; big endian.
std::vector<LogEvent> parse_lcm_log(const std::string& bytes, std::string* error) {
  std::vector<LogEvent> out;
  size_t pos = 0;
  while (pos + 28 <= bytes.size()) {
    if (be(bytes, pos, 4) != 0xEDA1DA01u) {
      *error = "bad sync word at offset " + std::to_string(pos);
      return out;
    }
    LogEvent e;
    e.event_number = static_cast<int64_t>(be(bytes, pos + 4, 8));
    e.timestamp_us = static_cast<int64_t>(be(bytes, pos + 12, 8));
    uint32_t clen = static_cast<uint32_t>(be(bytes, pos + 20, 4)), dlen = static_cast<uint32_t>(be(bytes, pos + 24, 4));
    pos += 28;
    if (pos + clen + dlen > bytes.size()) break;  // last event cut by the logger's shutdown
    e.channel = bytes.substr(pos, clen);
    e.data = bytes.substr(pos + clen, dlen);
    pos += clen + dlen;
    out.push_back(std::move(e));
  }
  return out;
}

TEST(LcmTools, LoggerRecordsAndLogplayerPlaysBackOurTraffic) {
  const std::string state_channel = channels::name(channels::kDefaultInstance, channels::kState);
  if (!std::filesystem::exists("/usr/bin/lcm-logger") || !std::filesystem::exists("/usr/bin/lcm-logplayer"))
    GTEST_SKIP() << "liblcm-bin not installed";
  const int live_port = 7850, replay_port = 7851;
  ChildProcess server;
  std::string err;
  const std::string server_log = "/tmp/tunesim-cli-test-lcmtools-server.log";
  ASSERT_TRUE(server.start({kBin + "/tunesim-server", "--key-file", tunesim::testing::test_key_file(), "--lcm-url", url(live_port), "--render", "false", "--track",
                            kSrc + "/data/tracks/gym.toml", "--tuning", kSrc + "/data/tunings/default.toml"},
                           server_log, &err))
      << err;
  bool up = false;
  for (int i = 0; i < 40 && !up; ++i)
    up = run_process({kBin + "/tunesim", "--key-file", tunesim::testing::test_key_file(), "--lcm-url", url(live_port), "--timeout", "0.5", "status"}, 5).exit_code == 0;
  ASSERT_TRUE(up) << read_text_file(server_log);

  // Record about 1.5 s of the live session, with one input so INPUT / INPUT_ACK are in it too.
  const std::string log_path = "/tmp/tunesim-cli-test-session.lcmlog";
  std::filesystem::remove(log_path);
  ChildProcess logger;
  ASSERT_TRUE(logger.start({"/usr/bin/lcm-logger", "-f", "--lcm-url=" + url(live_port), log_path},
                           "/tmp/tunesim-cli-test-lcm-logger.log", &err))
      << err;
  // Counts the STATEs already in the log (lcm-logger flushes every 100 ms by default) until
  // enough(count, state showing throttle 0.5) holds or 10 s pass.
  auto wait_for_log = [&](auto enough) {
    int states = 0;
    bool throttle = false;
    for (auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
         !enough(states, throttle) && std::chrono::steady_clock::now() < deadline;) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      std::string perr;
      states = 0;
      for (const LogEvent& e : parse_lcm_log(read_text_file(log_path), &perr)) {
        if (e.channel != state_channel) continue;
        ++states;
        std::string type;
        auto j = msgs::tunesim_schema().decode(reinterpret_cast<const uint8_t*>(e.data.data()), e.data.size(), &type);
        throttle |= j && (*j)["throttle"].get<double>() == 0.5;
      }
    }
    return enough(states, throttle);
  };
  // The logger records before the input is sent (a STATE is in the log), then until the input
  // shows and about 1.5 s of STATE at 100 Hz are in.
  EXPECT_TRUE(wait_for_log([](int states, bool) { return states >= 1; })) << "lcm-logger wrote no STATE";
  EXPECT_EQ(run_process({kBin + "/tunesim", "--key-file", tunesim::testing::test_key_file(), "--lcm-url", url(live_port), "input", "--throttle", "0.5"}, 10).exit_code, 0);
  EXPECT_TRUE(wait_for_log([](int states, bool throttle) { return throttle && states >= 150; }))
      << "the log did not reach 150 STATEs with the input";
  logger.stop();
  EXPECT_EQ(server.stop(), 0);

  std::vector<LogEvent> events = parse_lcm_log(read_text_file(log_path), &err);
  ASSERT_TRUE(err.empty()) << err;
  std::map<std::string, int> per_channel;
  int64_t last_tick = -1;
  bool ticks_increase = true, saw_throttle = false;
  for (const LogEvent& e : events) {
    ++per_channel[e.channel];
    if (e.channel.rfind(channels::kPrefix, 0) != 0) continue;  // e.g. LCM_SELF_TEST from lcm_create
    std::string type;
    auto j = msgs::tunesim_schema().decode(reinterpret_cast<const uint8_t*>(e.data.data()), e.data.size(), &type);
    if (!j) {
      ADD_FAILURE() << "undecodable " << e.channel << " (" << e.data.size() << " bytes): " << j.error().message;
      continue;
    }
    if (e.channel == state_channel) {
      EXPECT_EQ(type, "tunesim.state_t");
      int64_t tick = (*j)["tick"].get<int64_t>();
      ticks_increase &= tick > last_tick;
      last_tick = tick;
      saw_throttle |= (*j)["throttle"].get<double>() == 0.5;
    }
  }
  EXPECT_GT(per_channel[state_channel], 80) << "STATE at 100 Hz for ~1.5 s";
  EXPECT_GE(per_channel[channels::name(channels::kDefaultInstance, channels::kInput)], 1);
  EXPECT_GE(per_channel[channels::name(channels::kDefaultInstance, channels::kInputAck)], 1);
  EXPECT_TRUE(ticks_increase);
  EXPECT_TRUE(saw_throttle) << "the recorded STATE shows the input";

  // The Java classes of the types jar (what lcm-spy loads) decode every recorded message.
  const std::string jar = std::filesystem::path(kBin).parent_path().string() + "/msgs/tunesim-types.jar";
  if (std::filesystem::exists(jar) && std::filesystem::exists("/usr/bin/java")) {
    ProcessResult java = run_process({"/usr/bin/java", "-cp", "/usr/share/java/lcm.jar:" + jar,
                                  kSrc + "/tests/integration/cli/DecodeLcmLog.java", log_path, jar},
                                 120);
    ASSERT_EQ(java.exit_code, 0) << java.err;
    std::istringstream lines(java.out);
    std::string channel, cls;
    int decoded = 0, failed = 0, java_states = 0;
    while (lines >> channel >> cls >> decoded >> failed) {
      if (channel.rfind(channels::kPrefix, 0) != 0) continue;
      EXPECT_EQ(failed, 0) << channel << " has messages the Java types cannot decode";
      EXPECT_NE(cls, "?") << channel;
      if (channel == state_channel) {
        EXPECT_EQ(cls, "tunesim.state_t");
        java_states = decoded;
      }
    }
    EXPECT_EQ(java_states, per_channel[state_channel]) << java.out;
  }

  // Play it back on another port (the daemon is gone): tunesim spy sees the recorded STATE.
  ChildProcess player;
  ASSERT_TRUE(player.start({"/usr/bin/lcm-logplayer", "--lcm-url=" + url(replay_port), log_path},
                           "/tmp/tunesim-cli-test-lcm-logplayer.log", &err))
      << err;
  ProcessResult spy = run_process(
      {kBin + "/tunesim", "--lcm-url", url(replay_port), "--json", "spy", "--once", "--duration", "1.2"}, 10);
  player.stop();
  ASSERT_EQ(spy.exit_code, 0) << spy.err;
  nlohmann::json j = nlohmann::json::parse(spy.out);
  int played_states = 0;
  for (const auto& c : j["channels"])
    if (c["channel"] == state_channel) {
      EXPECT_EQ(c["type"], "tunesim.state_t");
      EXPECT_EQ(c["undecodable"], 0);
      played_states = c["count"].get<int>();
    }
  EXPECT_GT(played_states, 50) << spy.out;
}

TEST(LcmTools, TypesJarHasEveryMessageForLcmSpy) {
  const std::string jar = std::filesystem::path(kBin).parent_path().string() + "/msgs/tunesim-types.jar";
  if (!std::filesystem::exists(jar)) GTEST_SKIP() << jar << " not built (no JDK)";
  if (!std::filesystem::exists("/usr/bin/jar") && !std::filesystem::exists("/usr/bin/unzip"))
    GTEST_SKIP() << "no jar / unzip to list the jar";
  ProcessResult r = std::filesystem::exists("/usr/bin/jar") ? run_process({"/usr/bin/jar", "tf", jar}, 30)
                                                        : run_process({"/usr/bin/unzip", "-l", jar}, 30);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const auto& [name, st] : msgs::tunesim_schema().structs()) {
    std::string cls = st.package + "/" + st.name + ".class";
    EXPECT_NE(r.out.find(cls), std::string::npos) << cls << " missing from " << jar;
  }
}

// `tunesim lcm-spy` starts the stock GUI with lcm.jar, jchart2d.jar and the types jar: under a
// virtual display it finds every message type and prints no class-discovery error (without
// jchart2d it prints ~26 lines of them, and a channel's detail view throws NoClassDefFoundError).
TEST(LcmTools, LcmSpyCommandStartsTheStockSpyWithEveryTypeAndJchart2d) {
  const std::string jar = std::filesystem::path(kBin).parent_path().string() + "/msgs/tunesim-types.jar";
  ProcessResult printed = run_process({kBin + "/tunesim", "--lcm-url", url(7852), "lcm-spy", "--print-command"}, 10);
  ASSERT_EQ(printed.exit_code, 0) << printed.err;
  EXPECT_NE(printed.out.find("/usr/share/java/lcm.jar:/usr/share/java/jchart2d.jar:" + jar), std::string::npos)
      << printed.out;
  EXPECT_NE(printed.out.find("lcm.spy.Spy --lcm-url=" + url(7852)), std::string::npos) << printed.out;

  ProcessResult missing = run_process({kBin + "/tunesim", "lcm-spy", "--types-jar", "/nonexistent/types.jar"}, 10);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("jar '/nonexistent/types.jar' not found: --types-jar"), std::string::npos) << missing.err;

  ASSERT_TRUE(std::filesystem::exists("/usr/bin/xvfb-run")) << "scripts/deps.sh installs xvfb";
  // The X authority file is the test's own (-f): xvfb-run then makes no temporary directory of
  // its own, whose removal once failed on a busy machine (exit 5, not the spy's status).
  const std::string xauth = (std::filesystem::temp_directory_path() /
                             ("tunesim-spy-test-" + std::to_string(getpid()) + ".xauth")).string();
  ProcessResult spy = run_process({"/usr/bin/xvfb-run", "-a", "-f", xauth, "/usr/bin/timeout", "6", kBin + "/tunesim",
                                   "--lcm-url", url(7852), "lcm-spy"},
                                  60);
  std::filesystem::remove(xauth);
  const std::string all = spy.out + spy.err;
  EXPECT_EQ(spy.exit_code, 124) << "still running when timeout stopped it: " << all;
  EXPECT_NE(all.find("Found " + std::to_string(msgs::tunesim_schema().structs().size()) + " LCM types"),
            std::string::npos)
      << all;
  for (const char* bad : {"Exception", "Error", "NoClassDefFound"})
    EXPECT_EQ(all.find(bad), std::string::npos) << bad << " in: " << all;
}

}  // namespace
}  // namespace tunesim::test
