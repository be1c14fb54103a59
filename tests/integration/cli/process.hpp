#pragma once
// Child processes for the CLI integration tests: the daemon in the background, and one-shot
// `tunesim` runs whose stdout, stderr and exit status are captured.
#include <string>
#include <vector>

namespace tunesim::test {

struct RunResult {
  int exit_code = -1;      // -1 when killed by the timeout or a signal
  std::string out, err;
  bool timed_out = false;
};

// Runs argv[0] (a path) with the arguments; kills it after timeout_s.
RunResult run_process(const std::vector<std::string>& argv, double timeout_s);

class ChildProcess {
 public:
  ChildProcess() = default;
  ~ChildProcess() { stop(); }
  // Starts argv with stdout/stderr appended to log_path. False with *error when exec fails.
  bool start(const std::vector<std::string>& argv, const std::string& log_path, std::string* error);
  // SIGTERM, then SIGKILL after grace_s; returns the exit status (-1 if killed by a signal).
  int stop(double grace_s = 3.0);
  bool running() const;
  int pid() const { return pid_; }

 private:
  int pid_ = -1;
};

std::string read_file(const std::string& path);

}  // namespace tunesim::test
