// ChildProcess and run_process: a child dies with the thread that started it, so a test that is
// killed leaves no daemon behind; a child that outlives nothing keeps running.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <chrono>
#include <thread>

#include "tests/support/child_process.hpp"

namespace tunesim::test {
namespace {

using namespace std::chrono_literals;

// Reaps pid if it has ended within timeout; true when it did.
bool ended_within(pid_t pid, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return true;
    std::this_thread::sleep_for(20ms);
  }
  return false;
}

TEST(ChildProcess, DiesWithTheThreadThatStartedIt) {
  pid_t pid = -1;
  std::thread starter([&] {
    auto* p = new ChildProcess;  // never stopped: only the starter's end can take it down
    ASSERT_TRUE(p->start({"sleep", "30"}, SpawnOptions{}));
    pid = p->pid();
  });
  starter.join();
  ASSERT_GT(pid, 0);
  EXPECT_TRUE(ended_within(pid, 5000ms)) << "the child outlived the thread that started it";
}

TEST(ChildProcess, KeepsRunningWhileItsStarterLives) {
  ChildProcess p;
  ASSERT_TRUE(p.start({"sleep", "30"}, SpawnOptions{}));
  std::this_thread::sleep_for(300ms);
  EXPECT_TRUE(p.running());
  p.stop(3000ms);
  EXPECT_FALSE(p.running());
}

}  // namespace
}  // namespace tunesim::test
