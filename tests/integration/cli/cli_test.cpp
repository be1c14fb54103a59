// The real `tunesim` binary against the real tunesim-server (a child process on its own LCM
// port / DDS domain per test), on both transports: exit statuses and --json output.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "tests/support/child_process.hpp"
#include "tests/support/test_key.hpp"

namespace tunesim::test {
namespace {

using nlohmann::json;

const std::string kBin = TUNESIM_BIN_DIR;
const std::string kSrc = TUNESIM_SOURCE_DIR;
const std::string kCli = kBin + "/tunesim";
const std::string kServer = kBin + "/tunesim-server";

std::string lcm_url(int port) {
  return "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0&recv_buf_size=2097152";
}

// Status fields may come as booleans or 0 / 1.
bool truthy(const json& j) { return j.is_boolean() ? j.get<bool>() : j.get<double>() != 0; }

void sleep_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

// Polls done() every 50 ms until it holds or timeout_s passes: a wait on a condition, not a time.
template <class F>
bool eventually(F done, double timeout_s = 10) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    sleep_s(0.05);
  }
  return true;
}

json parse_json(const ProcessResult& r) {
  json j = json::parse(r.out, nullptr, false);
  EXPECT_FALSE(j.is_discarded()) << "stdout is not JSON:\n" << r.out << "\nstderr:\n" << r.err;
  return j;
}

class CliTest : public ::testing::TestWithParam<std::string> {
 protected:
  // slot: unique per test so tests run in parallel; LCM port 7800 + slot, DDS domain 30 + slot.
  void start_server(int slot, std::vector<std::string> extra = {}) {
    slot_ = slot;
    std::vector<std::string> argv{kServer};
    for (const std::string& a : transport_args()) argv.push_back(a);
    bool render = false;
    for (const std::string& a : extra) render |= a == "--render";
    if (!render) {
      argv.push_back("--render");
      argv.push_back("false");
    }
    for (const std::string& a : {std::string("--track"),
                                 kSrc + "/data/tracks/gym.toml", std::string("--tuning"),
                                 kSrc + "/data/tunings/default.toml"})
      argv.push_back(a);
    for (const std::string& a : extra) argv.push_back(a);
    log_path_ = "/tmp/tunesim-cli-test-server-" + GetParam() + "-" + std::to_string(slot) + ".log";
    std::string err;
    ASSERT_TRUE(server_.start(argv, log_path_, &err)) << err;
    for (int i = 0; i < 40; ++i) {
      ProcessResult r = cli({"--timeout", "0.5", "status"}, 5);
      if (r.exit_code == 0) return;
      ASSERT_TRUE(server_.running()) << "tunesim-server exited:\n" << read_text_file(log_path_);
    }
    FAIL() << "tunesim-server did not answer status:\n" << read_text_file(log_path_);
  }
  void use_slot(int slot) { slot_ = slot; }

  void TearDown() override {
    if (server_.running()) {
      int code = server_.stop();
      EXPECT_EQ(code, 0) << "server exit status; log:\n" << read_text_file(log_path_);
    }
  }

  std::vector<std::string> transport_args() const {
    const std::string key = tunesim::testing::test_key_file();
    if (GetParam() == "dds") return {"--transport", "dds", "--dds-domain", std::to_string(30 + slot_), "--key-file", key};
    return {"--transport", "lcm", "--lcm-url", lcm_url(7800 + slot_), "--key-file", key};
  }

  ProcessResult cli(const std::vector<std::string>& args, double timeout_s = 20) {
    std::vector<std::string> argv{kCli};
    for (const std::string& a : transport_args()) argv.push_back(a);
    for (const std::string& a : args) argv.push_back(a);
    return run_process(argv, timeout_s);
  }

  json state() {
    ProcessResult r = cli({"--json", "watch", "--once"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return parse_json(r);
  }
  int64_t status_tick() {
    ProcessResult r = cli({"--json", "status"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return parse_json(r)["result"]["tick"].get<int64_t>();
  }

  int slot_ = 0;
  ChildProcess server_;
  std::string log_path_;
};

TEST_P(CliTest, StatusReportsTheServer) {
  start_server(0);
  ProcessResult r = cli({"--json", "status"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  json j = parse_json(r);
  EXPECT_TRUE(j["ok"].get<bool>());
  EXPECT_EQ(j["command"], "status");
  EXPECT_EQ(j["result"]["transport"], GetParam());
  EXPECT_GT(j["result"]["tick"].get<int64_t>(), 0);
  EXPECT_GE(j["attempts"].get<int>(), 1);
  // Text output too.
  ProcessResult t = cli({"status"});
  EXPECT_EQ(t.exit_code, 0);
  EXPECT_NE(t.out.find("status: ok"), std::string::npos) << t.out;
}

TEST_P(CliTest, PauseStopsTicksStepAdvancesExactlyPlayResumes) {
  start_server(1);
  ProcessResult p = cli({"--json", "pause"});
  ASSERT_EQ(p.exit_code, 0) << p.err;
  int64_t t0 = status_tick();
  sleep_s(0.3);
  EXPECT_EQ(status_tick(), t0) << "ticks advanced while paused";
  ProcessResult s = cli({"--json", "step", "137"});
  ASSERT_EQ(s.exit_code, 0) << s.err;
  EXPECT_EQ(parse_json(s)["tick"].get<int64_t>(), t0 + 137);
  ProcessResult st = cli({"--json", "status"});
  ASSERT_EQ(st.exit_code, 0) << st.err;
  json sj = parse_json(st);
  EXPECT_EQ(sj["result"]["tick"].get<int64_t>(), t0 + 137);
  EXPECT_TRUE(truthy(sj["result"]["paused"]));
  // No ticks, but a paused server repeats its STATE once a second: watch shows where it is.
  ProcessResult w = cli({"--json", "--timeout", "3", "watch", "--once"});
  ASSERT_EQ(w.exit_code, 0) << w.err;
  EXPECT_EQ(parse_json(w)["tick"].get<int64_t>(), t0 + 137) << w.out;
  ASSERT_EQ(cli({"play"}).exit_code, 0);
  EXPECT_TRUE(eventually([&] { return status_tick() > t0 + 137 + 100; })) << "no ticks after play";
}

TEST_P(CliTest, InputChangesTheCarsState) {
  start_server(2);
  json before = state();
  EXPECT_DOUBLE_EQ(before["throttle"].get<double>(), 0.0);
  ProcessResult r = cli({"--json", "input", "--throttle", "1", "--steer", "0.1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  json ack = parse_json(r);
  EXPECT_TRUE(ack["ok"].get<bool>());
  EXPECT_GE(ack["applied_tick"].get<int64_t>(), before["tick"].get<int64_t>());
  json after;
  EXPECT_TRUE(eventually([&] {
    after = state();
    return after["speed_m_per_s"].get<double>() > 1.0;
  })) << "full throttle for 10 s did not move the car past 1 m/s: " << after.dump();
  EXPECT_DOUBLE_EQ(after["throttle"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(after["steer"].get<double>(), 0.1);
}

TEST_P(CliTest, BadValuesExitNonZeroNamingTheField) {
  start_server(3);
  struct Case {
    std::vector<std::string> args;
    int exit_code;
    std::string field;
  };
  const Case cases[] = {
      {{"input", "--throttle", "1.5"}, 2, "throttle = 1.5 out of range [0, 1]"},          // client check
      {{"input", "--throttle", "1.5", "--raw"}, 1, "throttle"},                           // server check
      {{"input", "--steer", "nan", "--raw"}, 1, "steer"},
      {{"input", "--brake", "-0.5", "--raw"}, 1, "brake"},
      {{"input", "--event", "warp"}, 2, "event = 'warp'"},
      {{"step", "0"}, 2, "count = 0 out of range [1, 1000000]"},
      {{"mode", "factor", "500"}, 2, "factor = 500 out of range [0.01, 100]"},
      {{"mode", "factor", "0.005"}, 2, "factor = 0.005 out of range [0.01, 100]"},
      {{"mode", "warp"}, 2, "mode = 'warp'"},
      {{"tune", "set", "suspension.damping_factor=7"}, 1, "damping_factor"},
      {{"tune", "set", "nonsense.key=1"}, 1, "nonsense.key"},
      {{"spy", "--all", "--pattern", "TUNESIM/x/.*"}, 2, "--all and --pattern 'TUNESIM/x/.*' exclude each other"},
  };
  for (const Case& c : cases) {
    ProcessResult r = cli(c.args);
    std::string cmd;
    for (const auto& a : c.args) cmd += a + " ";
    EXPECT_EQ(r.exit_code, c.exit_code) << cmd << "\n" << r.err;
    EXPECT_NE(r.err.find(c.field), std::string::npos) << cmd << ": stderr does not name the field:\n" << r.err;
  }
  ProcessResult t = run_process({kCli, "--transport", "carrier-pigeon", "status"}, 10);
  EXPECT_EQ(t.exit_code, 2);
  EXPECT_NE(t.err.find("transport = 'carrier-pigeon' is not one of: lcm, dds"), std::string::npos) << t.err;
  // Rejected inputs changed nothing.
  json st = state();
  EXPECT_DOUBLE_EQ(st["throttle"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(st["steer"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(st["brake"].get<double>(), 0.0);
  EXPECT_EQ(st["tuning_revision"].get<int64_t>(), 0);
  // --json error documents.
  ProcessResult j = cli({"--json", "input", "--throttle", "2", "--raw"});
  EXPECT_EQ(j.exit_code, 1);
  json e = parse_json(j);
  EXPECT_FALSE(e["ok"].get<bool>());
  EXPECT_NE(e["error"].get<std::string>().find("throttle"), std::string::npos);
}

TEST_P(CliTest, TuneSetKeyValueChangesThePhysics) {
  start_server(4);
  json before = state();
  ProcessResult g = cli({"--json", "tune", "get"});
  ASSERT_EQ(g.exit_code, 0) << g.err;
  ProcessResult s = cli({"--json", "tune", "set", "suspension.grounded_length_m=0.22"});
  ASSERT_EQ(s.exit_code, 0) << s.err;
  EXPECT_TRUE(parse_json(s)["ok"].get<bool>());
  // Grounded length 0.30 -> 0.22 m: the idle car sits about 8 cm lower. Poll until it has settled
  // there: at the new revision, moved down by more than 1 cm, two STATEs 0.1 s apart within 1 mm.
  json after;
  double dz = 0;
  double last_z = before["position_m"][2].get<double>();
  for (auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(15);
       std::chrono::steady_clock::now() < deadline;) {
    after = state();
    const double z = after["position_m"][2].get<double>();
    dz = before["position_m"][2].get<double>() - z;
    const bool settled = std::fabs(z - last_z) < 1e-3 && dz > 0.01;
    last_z = z;
    if (after["tuning_revision"].get<int64_t>() > before["tuning_revision"].get<int64_t>() && settled) break;
    sleep_s(0.1);
  }
  EXPECT_GT(after["tuning_revision"].get<int64_t>(), before["tuning_revision"].get<int64_t>());
  EXPECT_NEAR(dz, 0.08, 0.03) << "z before " << before["position_m"][2] << " after " << after["position_m"][2];
  ProcessResult g2 = cli({"--json", "tune", "get"});
  ASSERT_EQ(g2.exit_code, 0);
  EXPECT_NE(g2.out.find("0.22"), std::string::npos);
}

TEST_P(CliTest, SpyOnceSeesStateAtItsRate) {
  start_server(5);
  ProcessResult r = cli({"--json", "spy", "--once", "--duration", "1.5"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  json j = parse_json(r);
  EXPECT_EQ(j["transport"], GetParam());
  const json* state = nullptr;
  for (const json& c : j["channels"])
    if (c["channel"] == "TUNESIM/sim/STATE") state = &c;
  ASSERT_NE(state, nullptr) << r.out;
  EXPECT_EQ((*state)["type"], "tunesim.state_t");
  EXPECT_GT((*state)["count"].get<int64_t>(), 80);
  EXPECT_NEAR((*state)["hz"].get<double>(), 100.0, 25.0);  // server default STATE rate 100 Hz
  EXPECT_EQ((*state)["undecodable"].get<int64_t>(), 0);
  EXPECT_GT((*state)["bandwidth_bytes_per_s"].get<double>(), 1000.0);
  EXPECT_GT((*state)["latest"]["tick"].get<int64_t>(), 0);
  // Text view names the channel and shows the decoded fields.
  ProcessResult t = cli({"spy", "--once", "--duration", "0.5", "--channel", "STATE"});
  EXPECT_EQ(t.exit_code, 0);
  EXPECT_NE(t.out.find("tunesim.state_t"), std::string::npos);
  EXPECT_NE(t.out.find("in_contact"), std::string::npos) << t.out;
  EXPECT_NE(t.out.find("suspension_compression"), std::string::npos);
}

TEST_P(CliTest, ScriptRunsATimeline) {
  start_server(6);
  ProcessResult r = cli({"--json", "script", kSrc + "/clients/scripts/smoke.tsim"}, 60);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  json j = parse_json(r);
  EXPECT_TRUE(j["ok"].get<bool>());
  int64_t origin = j["origin_tick"].get<int64_t>();
  int64_t last_applied = -1;
  for (const json& s : j["steps"]) {
    EXPECT_TRUE(s["ok"].get<bool>()) << s.dump();
    if (s.contains("applied_tick")) {
      int64_t applied = s["applied_tick"].get<int64_t>();
      EXPECT_GE(applied, origin + s["at"].get<int64_t>()) << "input applied before its stamp: " << s.dump();
      EXPECT_GT(applied, last_applied);
      last_applied = applied;
    }
  }
  EXPECT_GT(last_applied, origin + 800);
  // A script that fails to parse sends nothing and exits 2 naming file:line.
  std::string bad = "/tmp/tunesim-cli-test-bad-" + GetParam() + ".tsim";
  std::ofstream(bad) << "request pause\ninput throttle=3\n";
  ProcessResult b = cli({"script", bad});
  EXPECT_EQ(b.exit_code, 2);
  EXPECT_NE(b.err.find(bad + ":2: throttle = 3 out of range [0, 1]"), std::string::npos) << b.err;
  EXPECT_FALSE(state()["paused"].get<bool>()) << "the bad script's first line was sent";
  // A failing expect exits 1.
  std::string failing = "/tmp/tunesim-cli-test-expect-" + GetParam() + ".tsim";
  std::ofstream(failing) << "expect speed_m_per_s > 1000\n";
  ProcessResult f = cli({"script", failing});
  EXPECT_EQ(f.exit_code, 1);
  EXPECT_NE(f.err.find("FAILED"), std::string::npos) << f.err;
}

TEST_P(CliTest, ScriptDrivesClosedLoopFromState) {
  start_server(7);
  std::string path = "/tmp/tunesim-cli-test-drive-" + GetParam() + ".tsim";
  std::ofstream(path) << "track " << kSrc << "/data/tracks/gym.toml\nrequest reset\nrequest play\nwait ticks 200\n"
                      << "drive ticks 3000\nsummary\n";
  ProcessResult r = cli({"--json", "script", path}, 60);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  json j = parse_json(r);
  ASSERT_EQ(j["summaries"].size(), 1u);
  const json& s = j["summaries"][0];
  EXPECT_TRUE(s["completed"].get<bool>());
  EXPECT_GT(s["max_speed_m_per_s"].get<double>(), 5.0);
  EXPECT_GT(s["distance_m"].get<double>(), 10.0);
  EXPECT_GE(s["ticks"].get<int64_t>(), 3000);
  EXPECT_GT(s["inputs_sent"].get<int64_t>(), 100);
  EXPECT_EQ(s["wheels"].size(), 4u);
}

TEST_P(CliTest, NoServerTimesOutWithExitStatus3) {
  use_slot(8);  // nothing listens here
  auto t0 = std::chrono::steady_clock::now();
  ProcessResult r = cli({"--json", "--timeout", "0.6", "status"});
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_LT(s, 5.0);
  EXPECT_NE(r.err.find("timeout"), std::string::npos);
  EXPECT_FALSE(parse_json(r)["ok"].get<bool>());
  ProcessResult w = cli({"--timeout", "0.5", "watch", "--once"});
  EXPECT_EQ(w.exit_code, 3);
  EXPECT_NE(w.err.find("within 0.5 s;"), std::string::npos) << "durations as people write them: " << w.err;
  ProcessResult spy = cli({"spy", "--once", "--duration", "0.5"});
  EXPECT_EQ(spy.exit_code, 3);
}

TEST_P(CliTest, ReplayCommandsRoundTrip) {
  const std::string data = "/tmp/tunesim-cli-test-data-" + GetParam() + "-" + std::to_string(::getpid());
  std::filesystem::remove_all(data);
  start_server(9, {"--data-dir", data});
  // Some history to work with: the revert and replay below need ticks 500..900 recorded.
  ASSERT_TRUE(eventually([&] { return status_tick() >= 1000; })) << "the server did not reach tick 1000";
  ProcessResult h = cli({"--json", "history"});
  ASSERT_EQ(h.exit_code, 0) << h.err;
  json hj = parse_json(h);
  if (hj["result"].contains("available") && !truthy(hj["result"]["available"]))
    GTEST_SKIP() << "server built without replay";
  EXPECT_GT(hj["result"]["snapshot_count"].get<int64_t>(), 0) << h.out;
  ASSERT_EQ(cli({"snapshot"}).exit_code, 0);
  const std::string name = "cli-test-" + GetParam() + ".tsr";
  const std::string file = data + "/" + name;
  ProcessResult save = cli({"--json", "save", name});
  ASSERT_EQ(save.exit_code, 0) << save.err;
  EXPECT_TRUE(std::filesystem::exists(file));
  EXPECT_GT(std::filesystem::file_size(file), 100u);
  ProcessResult again = cli({"save", name});
  EXPECT_EQ(again.exit_code, 1) << "an existing file is kept without --overwrite";
  EXPECT_NE(again.err.find("already exists"), std::string::npos) << again.err;
  ProcessResult over = cli({"save", "--overwrite", name});
  EXPECT_EQ(over.exit_code, 0) << over.err;
  ProcessResult rv = cli({"--json", "revert", "500"});
  ASSERT_EQ(rv.exit_code, 0) << rv.err;
  EXPECT_LE(parse_json(rv)["tick"].get<int64_t>(), 500);
  ProcessResult rp = cli({"--json", "replay", "500", "900"});
  ASSERT_EQ(rp.exit_code, 0) << rp.err;
  // The replay pauses at its end: wait for that, then it must be at TO, not past it.
  json st;
  EXPECT_TRUE(eventually([&] {
    ProcessResult r = cli({"--json", "status"});
    st = r.exit_code == 0 ? parse_json(r) : json();
    return st.contains("result") && truthy(st["result"]["paused"]) && st["result"]["tick"].get<int64_t>() >= 900;
  })) << st.dump();
  ASSERT_TRUE(st.contains("result"));
  EXPECT_EQ(st["result"]["tick"].get<int64_t>(), 900) << "replay stops at TO";
  // While replaying, inputs and retunes are not applied: the CLI says so and fails.
  ProcessResult tune = cli({"tune", "set", "suspension.damping_factor=0.7"});
  EXPECT_EQ(tune.exit_code, 1) << tune.out;
  EXPECT_NE(tune.err.find("take over first with `tunesim takeover`"), std::string::npos) << tune.err;
  ProcessResult in = cli({"input", "--throttle", "0.5"});
  EXPECT_EQ(in.exit_code, 1) << in.out;
  EXPECT_NE(in.err.find("not applied: the server is replaying"), std::string::npos) << in.err;
  ASSERT_EQ(cli({"takeover"}).exit_code, 0);
  ProcessResult ld = cli({"--json", "load", name});
  EXPECT_EQ(ld.exit_code, 0) << ld.err;
  ProcessResult bad = cli({"load", "/nonexistent/x.tsr"});
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("'/nonexistent/x.tsr': file names must be plain names inside the data directory"),
            std::string::npos)
      << bad.err;
  EXPECT_EQ(cli({"clear-history"}).exit_code, 0);
  std::filesystem::remove_all(data);
}

TEST_P(CliTest, FramesAreFetchedAndChecked) {
  start_server(10, {"--render", "true"});
  const std::string png = "/tmp/tunesim-cli-test-frame-" + GetParam() + ".png";
  std::filesystem::remove(png);
  ProcessResult f = cli({"--json", "--timeout", "20", "frame", "-o", png, "--size", "320x180"}, 60);
  if (f.exit_code == 1 && f.err.find("not available") != std::string::npos) GTEST_SKIP() << f.err;
  ASSERT_EQ(f.exit_code, 0) << f.err;
  json j = parse_json(f);
  EXPECT_EQ(j["width"], 320);
  EXPECT_EQ(j["height"], 180);
  EXPECT_TRUE(j["crc_ok"].get<bool>());
  std::string bytes = read_text_file(png);
  ASSERT_GT(bytes.size(), 8u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  EXPECT_EQ(static_cast<int64_t>(bytes.size()), j["bytes"].get<int64_t>());
  const std::string dir = "/tmp/tunesim-cli-test-frames-" + GetParam();
  std::filesystem::remove_all(dir);
  ProcessResult seq = cli({"--json", "--timeout", "20", "frames", "--fps", "10", "--count", "3", "--dir", dir, "--size", "160x90",
                       "--format", "rgba"},
                      60);
  ASSERT_EQ(seq.exit_code, 0) << seq.err;
  json sj = parse_json(seq);
  EXPECT_EQ(sj["frames"], 3);
  for (const json& fr : sj["files"]) EXPECT_EQ(std::filesystem::file_size(fr["path"].get<std::string>()), 160u * 90u * 4u);
  ProcessResult badsize = cli({"frame", "-o", png, "--size", "4000x100"});
  EXPECT_EQ(badsize.exit_code, 2);
  EXPECT_NE(badsize.err.find("width = 4000 out of range [16, 1920]"), std::string::npos) << badsize.err;
  ProcessResult badcam = cli({"frame", "-o", png, "--camera", "drone"});
  EXPECT_EQ(badcam.exit_code, 2);
  EXPECT_NE(badcam.err.find("camera = 'drone'"), std::string::npos);
}

// `tunesim frames --every-ticks N` takes frames by simulation tick: it pauses the server and steps
// it N ticks before each frame after the first, so replaying the same history twice gives the
// same ticks and the same bytes.
TEST_P(CliTest, FramesEveryTicksAreTheSameBytesOnEveryReplay) {
  start_server(12, {"--render", "true", "--paused"});
  auto grab = [&](const std::string& name) {
    const std::string dir = "/tmp/tunesim-cli-test-every-ticks-" + GetParam() + "-" + name;
    std::filesystem::remove_all(dir);
    ProcessResult r = cli({"--json", "--timeout", "20", "frames", "--every-ticks", "50", "--count", "4", "--dir", dir,
                       "--size", "160x90"},
                      90);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    std::vector<std::pair<int64_t, std::string>> frames;
    json j = parse_json(r);
    for (const json& f : j["files"]) frames.emplace_back(f["tick"].get<int64_t>(), read_text_file(f["path"].get<std::string>()));
    return frames;
  };
  const auto live = grab("live");
  ASSERT_EQ(live.size(), 4u);
  for (size_t i = 0; i < live.size(); ++i) EXPECT_EQ(live[i].first, static_cast<int64_t>(50 * i)) << "frame " << i;
  EXPECT_NE(live[0].second, live[3].second) << "the car moved between tick 0 and 150 (it settles on its springs)";
  ASSERT_EQ(cli({"revert", "0"}).exit_code, 0);
  const auto first = grab("replay1");
  ASSERT_EQ(cli({"revert", "0"}).exit_code, 0);
  const auto second = grab("replay2");
  ASSERT_EQ(first.size(), 4u);
  ASSERT_EQ(second.size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(first[i].first, live[i].first);
    EXPECT_EQ(second[i].first, live[i].first);
    EXPECT_TRUE(first[i].second == second[i].second) << "frame " << i << " differs between two replays";
  }
  ProcessResult bad = cli({"frames", "--every-ticks", "0", "--count", "2", "--dir", "/tmp/tunesim-cli-test-every-bad"});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("every-ticks = 0 out of range [1, 1000000]"), std::string::npos) << bad.err;
}

// `tunesim reset` releases what a script held: the brake held before it is off after it; an input
// sent after the reset holds again.
TEST_P(CliTest, ResetPutsHeldInputsToNeutral) {
  start_server(11);
  ProcessResult in = cli({"--json", "input", "--brake", "1", "--throttle", "0.4", "--steer", "0.2", "--handbrake", "1"});
  ASSERT_EQ(in.exit_code, 0) << in.err;
  json held = state();
  EXPECT_DOUBLE_EQ(held["brake"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(held["handbrake"].get<double>(), 1.0);
  ProcessResult r = cli({"--json", "reset"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const int64_t reset_tick = parse_json(r)["tick"].get<int64_t>();
  json after;
  EXPECT_TRUE(eventually([&] { return (after = state())["tick"].get<int64_t>() > reset_tick; }));
  EXPECT_DOUBLE_EQ(after["brake"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(after["throttle"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(after["steer"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(after["handbrake"].get<double>(), 0.0);
  ASSERT_EQ(cli({"input", "--brake", "1"}).exit_code, 0);
  EXPECT_DOUBLE_EQ(state()["brake"].get<double>(), 1.0);

  // SET_TUNING refuses a body that would sit in the road: grounded length 0.30 -> 0.16 m lowers
  // the default body underside from 0.1348 m to 0.1348 - 0.14 = -0.0052 m.
  ProcessResult low = cli({"tune", "set", "suspension.grounded_length_m=0.16"});
  EXPECT_NE(low.exit_code, 0);
  EXPECT_NE(low.err.find("the body would sit in the road at rest"), std::string::npos) << low.err;
  EXPECT_NE(low.err.find("raise suspension.grounded_length_m"), std::string::npos) << low.err;
}

INSTANTIATE_TEST_SUITE_P(Transports, CliTest, ::testing::Values("lcm", "dds"),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace tunesim::test
