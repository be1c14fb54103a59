#pragma once
// Child processes for tests and benches, started from an argv (execvp, never a shell):
// run_process() runs a program to completion and captures stdout, stderr and the exit status,
// ChildProcess keeps one running in the background (a daemon) with its output in a log file.
// Both bound the child's life: past a timeout it gets SIGTERM, then SIGKILL after a grace.
#include <sys/types.h>

#include <chrono>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace tunesim::test {

using std::chrono::milliseconds;

struct ProcessResult {
  int exit_code = -1;     // the exit status; -1 when it died of a signal, timed out or never started
  int term_signal = 0;    // the signal that ended it (0 if it exited)
  bool timed_out = false; // it outlived the timeout and was stopped
  std::string out, err;   // what it wrote (err is empty when merge_stderr)
  std::string error;      // why it could not be started (fork or exec failed), else empty
  bool ok() const { return exit_code == 0; }
};

struct RunOptions {
  milliseconds timeout{60000};   // then SIGTERM, and SIGKILL after grace
  milliseconds grace{2000};
  bool merge_stderr = false;     // stderr into out, interleaved as written (a shell's 2>&1)
  std::string stdin_data;        // written to the child's stdin, which is then closed
  std::string cwd;               // the child's working directory when not empty
  std::vector<std::pair<std::string, std::string>> env;  // set in the child (over the inherited ones)
};

// Runs argv[0] (a path, or a name looked up in PATH) with the rest as its arguments.
ProcessResult run_process(const std::vector<std::string>& argv, const RunOptions& options = {});
// The same with only a timeout (in seconds).
ProcessResult run_process(const std::vector<std::string>& argv, double timeout_s);

struct SpawnOptions {
  std::string stdout_path;   // stdout to this file (truncated) when not empty, else inherited
  std::string stderr_path;   // the same for stderr; the same path as stdout shares one file
  bool new_session = false;  // setsid() in the child, as a daemon runs (its own scheduler autogroup)
  std::string cwd;
  std::vector<std::pair<std::string, std::string>> env;
};

// A background child; stopped (SIGTERM, then SIGKILL after 3 s) at destruction if still running.
class ChildProcess {
 public:
  ChildProcess() = default;
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess() { stop(); }

  // Starts argv; false with *error when it is not executable or fork fails.
  bool start(const std::vector<std::string>& argv, const SpawnOptions& options, std::string* error = nullptr);
  // The same with stdout and stderr both to log_path.
  bool start(const std::vector<std::string>& argv, const std::string& log_path, std::string* error = nullptr) {
    SpawnOptions o;
    o.stdout_path = o.stderr_path = log_path;
    return start(argv, o, error);
  }
  // Sends sig and waits up to timeout for the exit; returns the exit status (128 + signal when
  // killed by one), or -1 if it is still running. *took is the time from the signal to the exit.
  int signal_and_wait(int sig, milliseconds timeout, milliseconds* took = nullptr);
  // SIGTERM, then SIGKILL after grace; the exit status as signal_and_wait (-1 if not started).
  int stop(milliseconds grace = milliseconds(3000));
  // Waits up to timeout for the exit without signalling; the status as signal_and_wait.
  int wait_exit(milliseconds timeout);
  bool running();
  pid_t pid() const { return pid_; }
  // Status of the exit once reaped (128 + signal for a signal), -1 before.
  int exit_status() const { return exit_status_; }

  // Waits until done(text of the stdout or stderr file) holds, the child exits or the timeout
  // passes; true only in the first case. Reads the file named in SpawnOptions.
  bool wait_for_output(const std::function<bool(const std::string&)>& done, milliseconds timeout);
  bool wait_for_output(const std::string& needle, milliseconds timeout);
  std::string output() const;  // the current text of the log file(s)

 private:
  bool reap(bool block);
  pid_t pid_ = -1;
  int exit_status_ = -1;
  std::string stdout_path_, stderr_path_;
};

std::string read_text_file(const std::string& path);

// A command line of options and paths without spaces or quotes, split at whitespace into an
// argv (no shell: nothing is expanded or redirected).
std::vector<std::string> split_words(const std::string& command_line);

}  // namespace tunesim::test
