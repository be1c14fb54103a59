#pragma once
// The injected clock: the only source of wall time in the sim thread, so tests are exact.
#include <cstdint>

namespace tunesim {

class Clock {
 public:
  virtual ~Clock() = default;
  virtual int64_t now_ns() = 0;
  virtual void sleep_until_ns(int64_t deadline_ns) = 0;
};

// CLOCK_MONOTONIC; sleeps with an absolute clock_nanosleep, then spins the last stretch
// (spin_ns) because the kernel wake-up alone is late by tens of microseconds.
class SteadyClock final : public Clock {
 public:
  explicit SteadyClock(int64_t spin_ns = 150000) : spin_ns_(spin_ns) {}
  int64_t now_ns() override;
  void sleep_until_ns(int64_t deadline_ns) override;

 private:
  int64_t spin_ns_;
};

// Time moves only when told to; sleeping jumps to the deadline.
class ManualClock final : public Clock {
 public:
  int64_t now_ns() override { return now_ns_; }
  void sleep_until_ns(int64_t deadline_ns) override {
    if (deadline_ns > now_ns_) now_ns_ = deadline_ns;
  }
  void advance_ns(int64_t d) { now_ns_ += d; }

 private:
  int64_t now_ns_ = 0;
};

}  // namespace tunesim
