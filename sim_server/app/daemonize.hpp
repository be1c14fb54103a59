#pragma once
// Background mode: fork, setsid, stdio to /dev/null (stderr to log_file when given), pid file.
// The parent waits until the child reports that it started (or why it failed) and exits with
// status 0 or 1 accordingly, so `tunesim-server --daemon` fails visibly.
#include <string>

#include "sim_server/util/result.hpp"

namespace tunesim::app {

// Returns in the child with the fd to report_ready() on; the parent never returns (exits). The
// error says which of pipe / fork / setsid failed.
Result<int> daemonize(const std::string& log_file);
// Child: tell the waiting parent the outcome (empty = started). Closes the fd.
void report_ready(int ready_fd, const std::string& error);

// Writes the pid; the error names the option and the path. remove_pid_file() at exit.
Result<void> write_pid_file(const std::string& path);
void remove_pid_file(const std::string& path);

}  // namespace tunesim::app
