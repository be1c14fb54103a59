// The daemon's sim thread: named tunesim-sim; by default (--sim-slice-us 100) it asks the kernel
// for a 0.1 ms slice under normal scheduling (app/thread_slice.hpp) so that it preempts other
// processes' busy threads when it wakes; --sim-slice-us 0 keeps the kernel's slice; out of range
// exits with status 2.
#include <dirent.h>
#include <sys/syscall.h>

#include <fstream>
#include <sstream>

#include "server_fixture.hpp"

namespace tunesim::testing {
namespace {

class SimThreadTest : public ServerTest {};

// The thread of pid named name: its tid, or 0.
pid_t thread_named(pid_t pid, const std::string& name) {
  const std::string dir = "/proc/" + std::to_string(pid) + "/task";
  DIR* d = opendir(dir.c_str());
  if (!d) return 0;
  pid_t found = 0;
  while (const dirent* e = readdir(d)) {
    std::string comm;
    std::getline(std::ifstream(dir + "/" + e->d_name + "/comm"), comm);
    if (comm == name) found = static_cast<pid_t>(std::atoi(e->d_name));
  }
  closedir(d);
  return found;
}

// se.slice (ns) from /proc/PID/task/TID/sched, or -1.
int64_t slice_ns(pid_t pid, pid_t tid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/task/" + std::to_string(tid) + "/sched");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("se.slice", 0) == 0) return std::stoll(line.substr(line.find(':') + 1));
  return -1;
}

// Whether this kernel keeps a requested slice (EEVDF custom slices, Linux 6.12+): tried on a
// thread of this test process.
bool kernel_keeps_slices() {
  struct {  // struct sched_attr, version 0
    uint32_t size, policy;
    uint64_t flags;
    int32_t nice;
    uint32_t priority;
    uint64_t runtime, deadline, period;
  } a{};
  a.size = sizeof a;
  a.runtime = 200000;
  int64_t got = -1;
  std::thread([&] {
    if (syscall(SYS_sched_setattr, 0, &a, 0) == 0) got = slice_ns(getpid(), static_cast<pid_t>(syscall(SYS_gettid)));
  }).join();
  return got == 200000;
}

TEST_P(SimThreadTest, ByDefaultItAsksForATenthOfAMillisecondSlice) {
  Start(18);
  const pid_t sim = thread_named(server_->pid(), "tunesim-sim");
  ASSERT_GT(sim, 0) << "no thread named tunesim-sim";
  if (!kernel_keeps_slices()) GTEST_SKIP() << "this kernel has no per-task slices (before Linux 6.12)";
  EXPECT_EQ(slice_ns(server_->pid(), sim), 100000);
  // Only the sim thread asks: the main thread keeps the kernel's slice.
  EXPECT_NE(slice_ns(server_->pid(), server_->pid()), 100000);
}

TEST_P(SimThreadTest, AsksForTheSliceItIsGiven) {
  Start(19, {"--sim-slice-us", "250"});
  const pid_t sim = thread_named(server_->pid(), "tunesim-sim");
  ASSERT_GT(sim, 0);
  if (!kernel_keeps_slices()) GTEST_SKIP() << "this kernel has no per-task slices (before Linux 6.12)";
  EXPECT_EQ(slice_ns(server_->pid(), sim), 250000);
}

TEST_P(SimThreadTest, SliceZeroKeepsTheKernelsSlice) {
  Start(17, {"--sim-slice-us", "0"});
  const pid_t sim = thread_named(server_->pid(), "tunesim-sim");
  ASSERT_GT(sim, 0);
  const int64_t s = slice_ns(server_->pid(), sim);
  EXPECT_NE(s, 100000);
  // The main thread was never changed: the sim thread has the same, default, slice.
  EXPECT_EQ(s, slice_ns(server_->pid(), server_->pid()));
}

TEST_P(SimThreadTest, OutOfRangeSliceExitsWithStatus2NamingTheOption) {
  test::RunOptions o;
  o.merge_stderr = true;
  o.timeout = 30s;
  const test::ProcessResult r = test::run_process(
      {std::string(TUNESIM_BIN_DIR) + "/tunesim-server", "--sim-slice-us", "50", "--render", "false", "--transport", GetParam()}, o);
  EXPECT_EQ(r.exit_code, 2) << r.error;
  EXPECT_NE(r.out.find("sim-slice-us = 50 out of range: 0 or [100, 100000]"), std::string::npos) << r.out;
}

INSTANTIATE_TEST_SUITE_P(Transports, SimThreadTest, ::testing::Values("lcm", "dds"), TransportName);

}  // namespace
}  // namespace tunesim::testing
