#pragma once
// Polls a condition until it holds or a deadline passes: the way tests wait for something to
// happen instead of sleeping for a guessed time.
#include <chrono>
#include <thread>

namespace tunesim::test {

// True as soon as done() is true; false if it is still false after timeout (checked once more
// at the deadline, so a condition that became true during the last poll interval still counts).
template <class Pred>
bool wait_until(Pred&& done, std::chrono::milliseconds timeout,
                std::chrono::milliseconds poll = std::chrono::milliseconds(10)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() >= deadline) return done();
    std::this_thread::sleep_for(poll);
  }
  return true;
}

}  // namespace tunesim::test
