#include "child_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

namespace tunesim::test {

namespace {

using Clock = std::chrono::steady_clock;

std::vector<char*> c_args(const std::vector<std::string>& argv) {
  std::vector<char*> out;
  for (const std::string& a : argv) out.push_back(const_cast<char*>(a.c_str()));
  out.push_back(nullptr);
  return out;
}

int status_code(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status); }

// In the child after fork: directory, environment, then exec; on failure writes errno to
// report_fd (close-on-exec, so the parent reads EOF when exec succeeded) and exits 127.
// The child dies with the thread that started it (PR_SET_PDEATHSIG): a test or bench that is
// killed must not leave a daemon ticking at 1 kHz beside the next ones. A daemon's own children
// (--daemon forks again) are not affected.
[[noreturn]] void exec_child(const std::vector<std::string>& argv, const std::string& cwd,
                             const std::vector<std::pair<std::string, std::string>>& env, int report_fd,
                             pid_t parent) {
  prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (getppid() != parent) _exit(127);  // the parent is already gone
  if (!cwd.empty() && chdir(cwd.c_str()) != 0) {
    const int e = errno;
    (void)!write(report_fd, &e, sizeof e);
    _exit(127);
  }
  for (const auto& [name, value] : env) setenv(name.c_str(), value.c_str(), 1);
  auto args = c_args(argv);
  execvp(args[0], args.data());
  const int e = errno;
  (void)!write(report_fd, &e, sizeof e);
  _exit(127);
}

// The errno the child reported before exec, or 0 when exec succeeded.
int read_exec_errno(int report_fd) {
  int e = 0;
  ssize_t n;
  do n = read(report_fd, &e, sizeof e);
  while (n < 0 && errno == EINTR);
  close(report_fd);
  return n == static_cast<ssize_t>(sizeof e) ? e : 0;
}

std::string exec_error(const std::vector<std::string>& argv, int e) {
  return "cannot run " + (argv.empty() ? std::string("(empty argv)") : argv[0]) + ": " + std::strerror(e);
}

}  // namespace

std::string read_text_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::vector<std::string> split_words(const std::string& command_line) {
  std::vector<std::string> out;
  std::istringstream in(command_line);
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

ProcessResult run_process(const std::vector<std::string>& argv, const RunOptions& o) {
  ProcessResult r;
  if (argv.empty()) {
    r.error = exec_error(argv, EINVAL);
    return r;
  }
  // stdin: the given bytes through a pipe, else /dev/null (as a program started from a daemon).
  const bool feed = !o.stdin_data.empty();
  int out_pipe[2], err_pipe[2] = {-1, -1}, in_pipe[2] = {-1, -1}, report[2];
  if (pipe2(out_pipe, O_CLOEXEC) != 0 || (!o.merge_stderr && pipe2(err_pipe, O_CLOEXEC) != 0) ||
      (feed && pipe2(in_pipe, O_CLOEXEC) != 0) || pipe2(report, O_CLOEXEC) != 0) {
    r.error = std::string("pipe: ") + std::strerror(errno);
    return r;
  }
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid == 0) {
    const int in_fd = feed ? in_pipe[0] : open("/dev/null", O_RDONLY);
    if (in_fd >= 0) dup2(in_fd, STDIN_FILENO);
    dup2(out_pipe[1], STDOUT_FILENO);
    dup2(o.merge_stderr ? out_pipe[1] : err_pipe[1], STDERR_FILENO);
    exec_child(argv, o.cwd, o.env, report[1], parent);
  }
  close(out_pipe[1]);
  if (err_pipe[1] >= 0) close(err_pipe[1]);
  if (feed) close(in_pipe[0]);
  close(report[1]);
  if (pid < 0) {
    r.error = std::string("fork: ") + std::strerror(errno);
    close(out_pipe[0]);
    if (err_pipe[0] >= 0) close(err_pipe[0]);
    if (feed) close(in_pipe[1]);
    close(report[0]);
    return r;
  }
  if (const int e = read_exec_errno(report[0])) r.error = exec_error(argv, e);

  // stdin on its own thread, so a child that writes before reading cannot deadlock with us.
  std::thread feeder([feed, fd = in_pipe[1], data = o.stdin_data] {
    if (!feed) return;
    // A child that exits without reading gives EPIPE here, not a SIGPIPE for the whole process.
    sigset_t pipe_signal;
    sigemptyset(&pipe_signal);
    sigaddset(&pipe_signal, SIGPIPE);
    pthread_sigmask(SIG_BLOCK, &pipe_signal, nullptr);
    size_t done = 0;
    while (done < data.size()) {
      const ssize_t n = write(fd, data.data() + done, data.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      done += static_cast<size_t>(n);
    }
    close(fd);
  });

  struct Stream {
    int fd;
    std::string* text;
  };
  std::vector<Stream> open_streams = {{out_pipe[0], &r.out}};
  if (err_pipe[0] >= 0) open_streams.push_back({err_pipe[0], &r.err});
  const auto deadline = Clock::now() + o.timeout;
  auto kill_deadline = Clock::time_point::max();
  int status = 0;
  bool reaped = false;
  char buf[65536];
  // Read until both pipes close; after the child is reaped, only what is already buffered
  // (a grandchild that inherited the pipes must not keep us waiting).
  while (!open_streams.empty()) {
    if (!reaped && waitpid(pid, &status, WNOHANG) == pid) reaped = true;
    const auto now = Clock::now();
    if (!reaped && now >= deadline && kill_deadline == Clock::time_point::max()) {
      r.timed_out = true;
      kill(pid, SIGTERM);
      kill_deadline = now + o.grace;
    }
    if (!reaped && now >= kill_deadline) kill(pid, SIGKILL);
    std::vector<pollfd> fds;
    for (const Stream& s : open_streams) fds.push_back({s.fd, POLLIN, 0});
    const int ready = poll(fds.data(), fds.size(), reaped ? 0 : 10);
    if (ready < 0 && errno != EINTR) break;
    if (ready <= 0) {
      if (reaped) break;
      continue;
    }
    for (size_t i = fds.size(); i-- > 0;) {
      if (!(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const ssize_t n = read(fds[i].fd, buf, sizeof buf);
      if (n > 0) {
        open_streams[i].text->append(buf, static_cast<size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        close(fds[i].fd);
        open_streams.erase(open_streams.begin() + static_cast<long>(i));
      }
    }
  }
  for (const Stream& s : open_streams) close(s.fd);
  if (!reaped) {
    // Pipes closed (or a read failed) before the exit: the timeout still bounds the wait.
    while (waitpid(pid, &status, WNOHANG) != pid) {
      const auto now = Clock::now();
      if (now >= deadline && kill_deadline == Clock::time_point::max()) {
        r.timed_out = true;
        kill(pid, SIGTERM);
        kill_deadline = now + o.grace;
      }
      if (now >= kill_deadline) kill(pid, SIGKILL);
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  feeder.join();
  if (r.timed_out) {
    if (WIFSIGNALED(status)) r.term_signal = WTERMSIG(status);
  } else if (WIFEXITED(status)) {
    r.exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    r.term_signal = WTERMSIG(status);
  }
  return r;
}

ProcessResult run_process(const std::vector<std::string>& argv, double timeout_s) {
  RunOptions o;
  o.timeout = std::chrono::duration_cast<milliseconds>(std::chrono::duration<double>(timeout_s));
  return run_process(argv, o);
}

bool ChildProcess::start(const std::vector<std::string>& argv, const SpawnOptions& o, std::string* error) {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (pid_ > 0) return fail("a child is already running");
  if (argv.empty()) return fail(exec_error(argv, EINVAL));
  stdout_path_ = o.stdout_path;
  stderr_path_ = o.stderr_path;
  exit_status_ = -1;
  int out_fd = -1, err_fd = -1;
  if (!o.stdout_path.empty()) {
    out_fd = open(o.stdout_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (out_fd < 0) return fail(o.stdout_path + ": " + std::strerror(errno));
  }
  if (!o.stderr_path.empty()) {
    err_fd = o.stderr_path == o.stdout_path ? out_fd : open(o.stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (err_fd < 0) {
      if (out_fd >= 0) close(out_fd);
      return fail(o.stderr_path + ": " + std::strerror(errno));
    }
  }
  int report[2];
  if (pipe2(report, O_CLOEXEC) != 0) return fail(std::string("pipe: ") + std::strerror(errno));
  const pid_t parent = getpid();
  pid_ = fork();
  if (pid_ == 0) {
    if (o.new_session) setsid();
    const int null_fd = open("/dev/null", O_RDONLY);
    if (null_fd >= 0) dup2(null_fd, STDIN_FILENO);
    if (out_fd >= 0) dup2(out_fd, STDOUT_FILENO);
    if (err_fd >= 0) dup2(err_fd, STDERR_FILENO);
    exec_child(argv, o.cwd, o.env, report[1], parent);
  }
  close(report[1]);
  if (out_fd >= 0) close(out_fd);
  if (err_fd >= 0 && err_fd != out_fd) close(err_fd);
  if (pid_ < 0) {
    close(report[0]);
    return fail(std::string("fork: ") + std::strerror(errno));
  }
  if (const int e = read_exec_errno(report[0])) {
    reap(true);
    pid_ = -1;
    return fail(exec_error(argv, e));
  }
  return true;
}

bool ChildProcess::reap(bool block) {
  if (pid_ <= 0) return exit_status_ != -1;
  int status = 0;
  if (waitpid(pid_, &status, block ? 0 : WNOHANG) != pid_) return false;
  exit_status_ = status_code(status);
  pid_ = -1;
  return true;
}

bool ChildProcess::running() { return pid_ > 0 && !reap(false); }

int ChildProcess::wait_exit(milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  while (running()) {
    if (Clock::now() >= deadline) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return exit_status_;
}

int ChildProcess::signal_and_wait(int sig, milliseconds timeout, milliseconds* took) {
  if (pid_ <= 0) return exit_status_;
  const auto t0 = Clock::now();
  kill(pid_, sig);
  const int code = wait_exit(timeout);
  if (code != -1 && took) *took = std::chrono::duration_cast<milliseconds>(Clock::now() - t0);
  return code;
}

int ChildProcess::stop(milliseconds grace) {
  if (pid_ <= 0) return exit_status_;
  const int code = signal_and_wait(SIGTERM, grace);
  if (code != -1) return code;
  kill(pid_, SIGKILL);
  reap(true);
  return exit_status_;
}

std::string ChildProcess::output() const {
  std::string text;
  if (!stdout_path_.empty()) text = read_text_file(stdout_path_);
  if (!stderr_path_.empty() && stderr_path_ != stdout_path_) text += read_text_file(stderr_path_);
  return text;
}

bool ChildProcess::wait_for_output(const std::function<bool(const std::string&)>& done, milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    const bool alive = running();  // before reading, so output written just before the exit counts
    if (done(output())) return true;
    if (!alive || Clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

bool ChildProcess::wait_for_output(const std::string& needle, milliseconds timeout) {
  return wait_for_output([&](const std::string& text) { return text.find(needle) != std::string::npos; }, timeout);
}

}  // namespace tunesim::test
