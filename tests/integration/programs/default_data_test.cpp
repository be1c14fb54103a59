// The offline programs find their default data (track, tuning, manoeuvres) wherever they are
// started: from a directory that has no data/ (the source tree's data/ is found), and, copied
// next to a data/ of their own, that one (sim_server/config/data_path.hpp).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/support/child_process.hpp"

namespace tunesim::test {
namespace {

namespace fs = std::filesystem;
const std::string kBin = TUNESIM_BIN_DIR;
const std::string kSrc = TUNESIM_SOURCE_DIR;

// A fresh empty directory under /tmp, removed at the end of the test.
struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("tunesim-data-test-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

// Runs argv (no shell) with dir as the working directory.
ProcessResult run_in(const fs::path& dir, const std::vector<std::string>& argv, double timeout_s = 120) {
  RunOptions o;
  o.cwd = dir.string();
  o.timeout = std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::duration<double>(timeout_s));
  return run_process(argv, o);
}

TEST(DefaultData, DemoDrivesALapFromAnotherDirectory) {
  TempDir tmp;
  ProcessResult r = run_in(tmp.path, {kBin + "/tunesim-demo", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("cannot open"), std::string::npos) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["lap_completed"], true) << r.out.substr(0, 400);
}

TEST(DefaultData, EvalFindsItsManoeuvresFromAnotherDirectory) {
  TempDir tmp;
  ProcessResult r = run_in(tmp.path, {kBin + "/tunesim-eval", "settle", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(nlohmann::json::accept(r.out)) << r.out.substr(0, 400);
}

#ifdef TUNESIM_TEST_HAVE_BENCH
TEST(DefaultData, BenchRunsFromAnotherDirectory) {
  TempDir tmp;
  ProcessResult r = run_in(tmp.path, {kBin + "/tunesim-bench", "--ticks", "1000", "--repeats", "1", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("cannot open"), std::string::npos) << r.err;
}
#endif

TEST(DefaultData, DataNextToTheExecutableComesFirst) {
  // A copy of tunesim-demo with a data/ beside it whose track is the gym circuit under another
  // name: the demo's default --track is that file, not the source tree's.
  TempDir tmp;
  fs::create_directories(tmp.path / "app" / "data" / "tracks");
  fs::create_directories(tmp.path / "app" / "data" / "tunings");
  fs::copy_file(kBin + "/tunesim-demo", tmp.path / "app" / "tunesim-demo");
  fs::copy_file(kSrc + "/data/tracks/gym.toml", tmp.path / "app" / "data" / "tracks" / "gym.toml");
  fs::copy_file(kSrc + "/data/tunings/default.toml", tmp.path / "app" / "data" / "tunings" / "default.toml");
  ProcessResult help = run_in(tmp.path, {"./app/tunesim-demo", "--help"}, 30);
  ASSERT_EQ(help.exit_code, 0) << help.err;
  const std::string own = (tmp.path / "app" / "data" / "tracks" / "gym.toml").string();
  EXPECT_NE(help.out.find(own), std::string::npos) << help.out;
  ProcessResult r = run_in(tmp.path, {"./app/tunesim-demo", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Without its data/ the copy falls back to the source tree's.
  fs::remove_all(tmp.path / "app" / "data");
  ProcessResult fallback = run_in(tmp.path, {"./app/tunesim-demo", "--help"}, 30);
  EXPECT_NE(fallback.out.find(kSrc + "/data/tracks/gym.toml"), std::string::npos) << fallback.out;
}

}  // namespace
}  // namespace tunesim::test
