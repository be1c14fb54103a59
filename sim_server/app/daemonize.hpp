#pragma once
// Background mode: fork, setsid, stdio to /dev/null (stderr to log_file when given), pid file.
// The parent waits until the child reports that it started (or why it failed) and exits with
// status 0 or 1 accordingly, so `tunesim-server --daemon` fails visibly.
#include <string>

namespace tunesim::app {

// Returns in the child (true) with *ready_fd set; the parent never returns (exits). false +
// error when fork / setsid failed.
bool daemonize(const std::string& log_file, int* ready_fd, std::string& error);
// Child: tell the waiting parent the outcome (empty = started). Closes the fd.
void report_ready(int ready_fd, const std::string& error);

// Writes the pid; empty on success. remove_pid_file() at exit.
std::string write_pid_file(const std::string& path);
void remove_pid_file(const std::string& path);

}  // namespace tunesim::app
