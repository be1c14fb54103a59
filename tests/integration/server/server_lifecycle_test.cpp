// The daemon's life cycle: SIGTERM / SIGINT exit cleanly within 1 s (0.3 s with the renderer); --daemon detaches and
// writes a pid file; bad options exit with status 2 naming the option.
#include <fstream>

#include "server_fixture.hpp"

namespace tunesim::testing {
namespace {

class LifecycleTest : public ServerTest {};

// Running and not a zombie (an orphan may wait for a reaper that never comes in a container).
bool alive(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string pid_s, comm, state;
  if (!(stat >> pid_s >> comm >> state)) return false;
  return state != "Z" && state != "X";
}

TEST_P(LifecycleTest, SigtermExitsCleanlyWithinOneSecond) {
  Start(7);
  ASSERT_TRUE(c().wait_for<tunesim::state_t>(c().states_, [](const auto&) { return true; }, 3000ms));
  std::chrono::milliseconds took{0};
  const int status = server_->signal_and_wait(SIGTERM, 1000ms, &took);
  EXPECT_EQ(status, 0) << "exit status (-1 = still running after 1 s)";
  EXPECT_LT(took.count(), 1000);
  // Ticks stop: no STATE after the exit.
  const size_t n = c().count(c().states_);
  std::this_thread::sleep_for(200ms);
  EXPECT_LE(c().count(c().states_), n + 1);
}

// With the OSMesa renderer running (its threads at SCHED_IDLE, which a busy machine starves):
// the exit used to wait for Mesa's exit handlers, 1.4 s to over a minute at load 16.
TEST_P(LifecycleTest, SigtermExitsPromptlyWithTheRendererRunning) {
  ep_.transport = GetParam();
  ep_.index = 29;  // LCM port 7729, DDS domain 39 (frames tests use 7900 + index)
  const std::string log = "/tmp/tunesim-server-test-" + ep_.transport + "-202.log";
  server_ = std::make_unique<ServerProcess>(ep_, std::vector<std::string>{"--render", "true"}, log);
  client_ = std::make_unique<TestClient>(ep_);
  ASSERT_TRUE(client_->wait_ready(60000ms)) << "see " << log;  // the renderer starts before the bus
  ASSERT_TRUE(c().wait_for<tunesim::state_t>(c().states_, [](const auto& s) { return s.tick > 100; }, 5000ms));
  std::chrono::milliseconds took{0};
  const int status = server_->signal_and_wait(SIGTERM, 3000ms, &took);
  EXPECT_EQ(status, 0) << "exit status (-1 = still running after 3 s)";
  // The goal is 0.3 s (measured: 40-160 ms at load 17, where the old exit took 1.4 s to over a
  // minute); the assertion leaves room for a machine at load 30, where the kernel alone may need
  // longer to schedule and reap the exiting threads.
  EXPECT_LT(took.count(), 1000);
}

TEST_P(LifecycleTest, SigintExitsCleanlyWhilePaused) {
  Start(8, {"--paused"});
  const int status = server_->signal_and_wait(SIGINT, 1000ms);
  EXPECT_EQ(status, 0);
}

TEST_P(LifecycleTest, DaemonModeWritesPidFileAndStopsOnSigterm) {
  ep_.transport = GetParam();
  ep_.index = 9;
  const std::string pid_file = "/tmp/tunesim-server-test-" + ep_.transport + ".pid";
  std::remove(pid_file.c_str());
  std::vector<std::string> argv = {std::string(TUNESIM_BIN_DIR) + "/tunesim-server", "--render", "false", "--daemon",
                                   "--pid-file", pid_file};
  for (auto& a : ep_.server_args()) argv.push_back(a);
  const test::ProcessResult started = test::run_process(argv, 30);  // the parent returns once the daemon started
  ASSERT_EQ(started.exit_code, 0) << started.out << started.err << started.error;
  std::ifstream f(pid_file);
  pid_t pid = 0;
  ASSERT_TRUE(f >> pid);
  ASSERT_GT(pid, 0);
  TestClient client(ep_);
  EXPECT_TRUE(client.wait_ready());
  ASSERT_EQ(kill(pid, SIGTERM), 0);
  const auto t0 = Clock::now();
  while (alive(pid) && Clock::now() - t0 < 1500ms) std::this_thread::sleep_for(10ms);
  EXPECT_FALSE(alive(pid)) << "daemon still running";
  EXPECT_LT(Clock::now() - t0, 1000ms);
  EXPECT_FALSE(std::ifstream(pid_file).good()) << "pid file not removed";
}

TEST_P(LifecycleTest, BadOptionsExitWithStatus2NamingTheOption) {
  const std::string bin = std::string(TUNESIM_BIN_DIR) + "/tunesim-server";
  auto run = [&](const std::string& args) {
    std::vector<std::string> argv = test::split_words(bin + " " + args + " --transport " + GetParam());
    test::RunOptions o;
    o.merge_stderr = true;  // the message may be on either stream
    o.timeout = 30s;
    const test::ProcessResult r = test::run_process(argv, o);
    return std::make_pair(r.exit_code, r.out + r.error);
  };
  auto [rc1, t1] = run("--dt 0.5");
  EXPECT_EQ(rc1, 2);
  EXPECT_NE(t1.find("dt = 0.5"), std::string::npos) << t1;
  auto [rc2, t2] = run("--state-rate-hz 5000");
  EXPECT_EQ(rc2, 2);
  EXPECT_NE(t2.find("state-rate-hz"), std::string::npos) << t2;
  auto [rc3, t3] = run("--track /nonexistent.toml --render false");
  EXPECT_EQ(rc3, 1);
  EXPECT_NE(t3.find("/nonexistent.toml"), std::string::npos) << t3;
  auto [rc4, t4] = run("--help");
  EXPECT_EQ(rc4, 0);
  EXPECT_NE(t4.find("--state-rate-hz"), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(Transports, LifecycleTest, ::testing::Values("lcm", "dds"), TransportName);

}  // namespace
}  // namespace tunesim::testing
