// Same initial state + same inputs = bit-identical state: within a process and across two.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "physics_test_support.hpp"
#include "tests/support/child_process.hpp"

namespace tunesim {
namespace {

uint64_t run_60s_of_random_driving(uint64_t seed) {
  const Track track = testing::load_track("gym.toml");
  World w = make_world(track, testing::default_physics());
  testing::RandomDriver driver(seed);
  TickInputs in;
  TickReport rep;
  for (int tick = 0; tick < 60000; ++tick) {
    in.values = driver.next();
    in.events.clear();
    if (tick % 7919 == 0) in.events.push_back(InputEvent::ShiftUp);
    if (tick == 30000) in.events.push_back(InputEvent::ResetCar);
    step_world(w, track, in, rep);
  }
  return testing::hash_world(w);
}

TEST(Determinism, SameInputsGiveBitIdenticalStateInOneProcess) {
  const uint64_t a = run_60s_of_random_driving(42);
  const uint64_t b = run_60s_of_random_driving(42);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, run_60s_of_random_driving(43)) << "different inputs should give a different state";
}

// Child mode: prints the hash and exits; the parent runs this same binary twice.
TEST(Determinism, ChildPrintsHash) {
  const char* out = std::getenv("TUNESIM_DETERMINISM_OUT");
  if (!out) GTEST_SKIP() << "only run as a child of SameInputsGiveBitIdenticalStateAcrossProcesses";
  std::ofstream(out) << run_60s_of_random_driving(42) << "\n";
}

TEST(Determinism, SameInputsGiveBitIdenticalStateAcrossProcesses) {
  if (std::getenv("TUNESIM_DETERMINISM_OUT")) GTEST_SKIP();
  std::string self(4096, '\0');
  self.resize(readlink("/proc/self/exe", self.data(), self.size()));
  uint64_t hashes[2];
  for (int i = 0; i < 2; ++i) {
    const std::string out = ::testing::TempDir() + "determinism_" + std::to_string(getpid()) + "_" + std::to_string(i);
    test::RunOptions o;
    o.env = {{"TUNESIM_DETERMINISM_OUT", out}};
    o.timeout = std::chrono::minutes(5);
    const test::ProcessResult child = test::run_process({self, "--gtest_filter=Determinism.ChildPrintsHash"}, o);
    ASSERT_EQ(child.exit_code, 0) << child.out << child.err << child.error;
    std::ifstream in(out);
    ASSERT_TRUE(in >> hashes[i]) << "child wrote no hash to " << out;
    std::remove(out.c_str());
  }
  EXPECT_EQ(hashes[0], hashes[1]);
  EXPECT_EQ(hashes[0], run_60s_of_random_driving(42)) << "child and parent disagree";
}

}  // namespace
}  // namespace tunesim
