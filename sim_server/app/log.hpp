#pragma once
// Minimal leveled logger for the daemon: one line per message on stderr (or the daemon's log
// file), "<wall time> <level> <message>". Thread-safe. Never used on the sim path for timing.
#include <string>
#include <string_view>

namespace tunesim::app {

enum class LogLevel : int { Debug = 0, Info = 1, Warn = 2, Error = 3, Off = 4 };

// "debug", "info", "warn", "error", "off"; false when unknown.
bool parse_log_level(std::string_view text, LogLevel& out);
void set_log_level(LogLevel level);
bool log_enabled(LogLevel level);
void log(LogLevel level, std::string_view message);

inline void log_debug(std::string_view m) { log(LogLevel::Debug, m); }
inline void log_info(std::string_view m) { log(LogLevel::Info, m); }
inline void log_warn(std::string_view m) { log(LogLevel::Warn, m); }
inline void log_error(std::string_view m) { log(LogLevel::Error, m); }

}  // namespace tunesim::app
