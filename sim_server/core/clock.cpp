#include "sim_server/core/clock.hpp"

#include <ctime>

namespace tunesim {

int64_t SteadyClock::now_ns() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

void SteadyClock::sleep_until_ns(int64_t deadline_ns) {
  const int64_t wake = deadline_ns - spin_ns_;
  if (wake > now_ns()) {
    timespec ts{static_cast<time_t>(wake / 1000000000LL), static_cast<long>(wake % 1000000000LL)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
    }
  }
  while (now_ns() < deadline_ns) {
  }
}

}  // namespace tunesim
