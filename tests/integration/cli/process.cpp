#include "process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

namespace tunesim::test {

std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

namespace {

std::vector<char*> c_args(const std::vector<std::string>& argv) {
  std::vector<char*> out;
  for (const std::string& a : argv) out.push_back(const_cast<char*>(a.c_str()));
  out.push_back(nullptr);
  return out;
}

int wait_with_timeout(int pid, double timeout_s, bool* timed_out) {
  auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  while (true) {
    int r = waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (std::chrono::steady_clock::now() > deadline) {
      *timed_out = true;
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

RunResult run_process(const std::vector<std::string>& argv, double timeout_s) {
  char out_path[] = "/tmp/tunesim-cli-test-out-XXXXXX";
  char err_path[] = "/tmp/tunesim-cli-test-err-XXXXXX";
  int out_fd = mkstemp(out_path), err_fd = mkstemp(err_path);
  RunResult r;
  int pid = fork();
  if (pid == 0) {
    dup2(out_fd, STDOUT_FILENO);
    dup2(err_fd, STDERR_FILENO);
    int null_fd = open("/dev/null", O_RDONLY);
    dup2(null_fd, STDIN_FILENO);
    auto args = c_args(argv);
    execv(args[0], args.data());
    _exit(127);
  }
  close(out_fd);
  close(err_fd);
  r.exit_code = wait_with_timeout(pid, timeout_s, &r.timed_out);
  r.out = read_file(out_path);
  r.err = read_file(err_path);
  unlink(out_path);
  unlink(err_path);
  return r;
}

bool ChildProcess::start(const std::vector<std::string>& argv, const std::string& log_path, std::string* error) {
  if (access(argv[0].c_str(), X_OK) != 0) {
    *error = argv[0] + " is not an executable (build it first)";
    return false;
  }
  int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_ = fork();
  if (pid_ == 0) {
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    auto args = c_args(argv);
    execv(args[0], args.data());
    _exit(127);
  }
  close(fd);
  return pid_ > 0;
}

bool ChildProcess::running() const {
  if (pid_ <= 0) return false;
  return waitpid(pid_, nullptr, WNOHANG) == 0;
}

int ChildProcess::stop(double grace_s) {
  if (pid_ <= 0) return -1;
  kill(pid_, SIGTERM);
  bool timed_out = false;
  int code = wait_with_timeout(pid_, grace_s, &timed_out);
  pid_ = -1;
  return code;
}

}  // namespace tunesim::test
