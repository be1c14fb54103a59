// `cmake --install build --prefix P` gives a working installation: the programs in P/bin, the
// shipped data in P/share/tunesim/data, and the installed programs, started from `/`, take their
// defaults from P/share/tunesim/data (sim_server/config/data_path.hpp), not from the source tree.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/support/child_process.hpp"
#include "tests/support/test_key.hpp"

namespace tunesim::test {
namespace {

namespace fs = std::filesystem;

// Installs the build once into a fresh prefix under /tmp for every test of this file.
class Install : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    prefix_ = fs::temp_directory_path() / ("tunesim-install-test-" + std::to_string(::getpid()));
    fs::remove_all(prefix_);
    install_ = run_process({TUNESIM_CMAKE_COMMAND, "--install", TUNESIM_BUILD_DIR, "--prefix", prefix_.string()}, 120);
  }
  static void TearDownTestSuite() { fs::remove_all(prefix_); }
  void SetUp() override { ASSERT_EQ(install_.exit_code, 0) << install_.out << install_.err; }

  static std::string bin(const std::string& program) { return (prefix_ / "bin" / program).string(); }
  static std::string data(const std::string& relative) {
    return (prefix_ / "share" / "tunesim" / "data" / relative).string();
  }
  // Runs argv (no shell) with / as the working directory.
  static ProcessResult run_from_root(const std::vector<std::string>& argv, double timeout_s = 120) {
    RunOptions o;
    o.cwd = "/";
    o.timeout = std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::duration<double>(timeout_s));
    return run_process(argv, o);
  }

  static inline fs::path prefix_;
  static inline ProcessResult install_;
};

TEST_F(Install, PutsProgramsInBinAndDataInShare) {
  for (const char* program : {"tunesim-server", "tunesim", "tunesim-tune", "tunesim-eval", "tunesim-replay", "tunesim-demo"})
    EXPECT_TRUE(fs::is_regular_file(bin(program))) << bin(program);
#ifdef TUNESIM_TEST_HAVE_BENCH
  EXPECT_TRUE(fs::is_regular_file(bin("tunesim-bench")));
#endif
  for (const char* file : {"tracks/gym.toml", "tunings/default.toml", "manoeuvres/settle.toml", "manoeuvres/lap.toml"})
    EXPECT_TRUE(fs::is_regular_file(data(file))) << data(file);
  // A build tool is not a program of the installation.
  EXPECT_FALSE(fs::exists(bin("tunesim-lcm-to-idl")));
}

TEST_F(Install, EvalRunsSettleFromRootWithTheInstalledManoeuvres) {
  const ProcessResult help = run_from_root({bin("tunesim-eval"), "--help"}, 30);
  ASSERT_EQ(help.exit_code, 0) << help.err;
  EXPECT_NE(help.out.find("--manoeuvre-dir TEXT=" + data("manoeuvres")), std::string::npos) << help.out;
  const ProcessResult r = run_from_root({bin("tunesim-eval"), "settle", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("cannot open"), std::string::npos) << r.err;
  EXPECT_TRUE(nlohmann::json::accept(r.out)) << r.out.substr(0, 400);
}

TEST_F(Install, DemoDrivesALapFromRootWithTheInstalledTrack) {
  const ProcessResult help = run_from_root({bin("tunesim-demo"), "--help"}, 30);
  ASSERT_EQ(help.exit_code, 0) << help.err;
  EXPECT_NE(help.out.find("--track TEXT=" + data("tracks/gym.toml")), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("--tuning TEXT=" + data("tunings/default.toml")), std::string::npos) << help.out;
  const ProcessResult r = run_from_root({bin("tunesim-demo"), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["lap_completed"], true) << r.out.substr(0, 400);
}

#ifdef TUNESIM_TEST_HAVE_BENCH
TEST_F(Install, BenchRunsFromRootWithTheInstalledTrack) {
  const ProcessResult help = run_from_root({bin("tunesim-bench"), "--help"}, 30);
  ASSERT_EQ(help.exit_code, 0) << help.err;
  EXPECT_NE(help.out.find("--track TEXT=" + data("tracks/gym.toml")), std::string::npos) << help.out;
  const ProcessResult r = run_from_root({bin("tunesim-bench"), "--ticks", "1000", "--repeats", "1", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
}
#endif

#ifdef TUNESIM_TEST_HAVE_TYPES_JAR
// The installed CLI's lcm-spy names the installed types jar (not the build tree's), and that
// jar exists; Java cannot open a window here, so the dry run prints the command instead.
TEST_F(Install, LcmSpyUsesTheInstalledTypesJar) {
  const std::string jar = (prefix_ / "share" / "tunesim" / "java" / "tunesim-types.jar").string();
  EXPECT_TRUE(fs::is_regular_file(jar)) << jar;
  const ProcessResult r = run_from_root({bin("tunesim"), "lcm-spy", "--print-command"}, 30);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  // java ... -cp <lcm.jar>:<jchart2d.jar>:<types jar> lcm.spy.Spy --lcm-url=...
  const size_t cp = r.out.find(" -cp ");
  ASSERT_NE(cp, std::string::npos) << r.out;
  const std::string class_path = r.out.substr(cp + 5, r.out.find(' ', cp + 5) - (cp + 5));
  EXPECT_EQ(class_path.substr(class_path.rfind(':') + 1), jar) << r.out;
  EXPECT_EQ(r.out.find(TUNESIM_BUILD_DIR), std::string::npos) << "names a file of the build tree: " << r.out;
  const ProcessResult help = run_from_root({bin("tunesim"), "lcm-spy", "--help"}, 30);
  EXPECT_NE(help.out.find(jar), std::string::npos) << "--help shows the resolved default:\n" << help.out;
}
#endif

TEST_F(Install, ServerStartsFromRootWithTheInstalledTrackAndTuning) {
  const std::string log = (prefix_ / "server.log").string();
  ChildProcess server;
  SpawnOptions spawn;
  spawn.stdout_path = log;
  spawn.stderr_path = log;
  spawn.cwd = "/";
  std::string error;
  ASSERT_TRUE(server.start({bin("tunesim-server"), "--json", "--render", "false", "--instance", "install_test", "--key-file",
                            tunesim::testing::test_key_file(), "--lcm-url", "udpm://239.255.76.67:7893?ttl=0",
                            "--data-dir", (prefix_ / "dd").string()},
                           spawn, &error))
      << error;
  // Started = its "started:" log line; at most 20 s on a loaded machine.
  const bool started = server.wait_for_output("started: instance 'install_test'", std::chrono::milliseconds(20000));
  const std::string text = read_text_file(log);
  ASSERT_TRUE(started) << text;
  EXPECT_EQ(server.stop(), 0) << text;
  const auto settings = nlohmann::json::parse(text.substr(0, text.find('\n')));
  EXPECT_EQ(settings["track"], data("tracks/gym.toml")) << text;
  EXPECT_EQ(settings["tuning"], data("tunings/default.toml")) << text;
}

}  // namespace
}  // namespace tunesim::test
