#include "sim_server/app/log.hpp"

#include <atomic>
#include <cstdio>
#include <ctime>
#include <mutex>

namespace tunesim::app {

namespace {
std::atomic<int> g_level{static_cast<int>(LogLevel::Info)};
std::mutex g_mutex;
const char* name(LogLevel l) {
  switch (l) {
    case LogLevel::Debug: return "debug";
    case LogLevel::Info: return "info";
    case LogLevel::Warn: return "warn";
    case LogLevel::Error: return "error";
    case LogLevel::Off: return "off";
  }
  return "?";
}
}  // namespace

bool parse_log_level(std::string_view text, LogLevel& out) {
  for (int i = 0; i <= static_cast<int>(LogLevel::Off); ++i)
    if (text == name(static_cast<LogLevel>(i))) {
      out = static_cast<LogLevel>(i);
      return true;
    }
  return false;
}

void set_log_level(LogLevel level) { g_level = static_cast<int>(level); }
bool log_enabled(LogLevel level) { return static_cast<int>(level) >= g_level.load() && level != LogLevel::Off; }

void log(LogLevel level, std::string_view message) {
  if (!log_enabled(level)) return;
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  tm t{};
  gmtime_r(&ts.tv_sec, &t);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%H:%M:%S", &t);
  std::lock_guard<std::mutex> lock(g_mutex);
  std::fprintf(stderr, "%s.%03ld tunesim-server %s: %.*s\n", stamp, ts.tv_nsec / 1000000, name(level),
               static_cast<int>(message.size()), message.data());
  std::fflush(stderr);
}

}  // namespace tunesim::app
