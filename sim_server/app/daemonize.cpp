#include "sim_server/app/daemonize.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>

namespace tunesim::app {

Result<int> daemonize(const std::string& log_file) {
  int fds[2];
  if (pipe(fds) != 0) return error(std::string("daemon: pipe failed: ") + std::strerror(errno));
  const pid_t pid = fork();
  if (pid < 0) return error(std::string("daemon: fork failed: ") + std::strerror(errno));
  if (pid > 0) {  // parent: wait for the child's report
    close(fds[1]);
    std::string msg;
    char buf[512];
    ssize_t n;
    while ((n = read(fds[0], buf, sizeof buf)) > 0) msg.append(buf, static_cast<size_t>(n));
    close(fds[0]);
    if (msg == "ok") std::_Exit(0);
    std::fprintf(stderr, "tunesim-server: %s\n", msg.empty() ? "daemon exited during start-up" : msg.c_str());
    std::_Exit(1);
  }
  close(fds[0]);
  if (setsid() < 0) return error(std::string("daemon: setsid failed: ") + std::strerror(errno));
  const int null_fd = open("/dev/null", O_RDWR);
  if (null_fd >= 0) {
    dup2(null_fd, STDIN_FILENO);
    dup2(null_fd, STDOUT_FILENO);
    dup2(null_fd, STDERR_FILENO);
    if (null_fd > STDERR_FILENO) close(null_fd);
  }
  if (!log_file.empty()) {
    const int log_fd = open(log_file.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (log_fd >= 0) {
      dup2(log_fd, STDERR_FILENO);
      if (log_fd > STDERR_FILENO) close(log_fd);
    }
  }
  return fds[1];
}

void report_ready(int ready_fd, const std::string& error) {
  if (ready_fd < 0) return;
  const std::string msg = error.empty() ? "ok" : error;
  ssize_t off = 0;
  while (off < static_cast<ssize_t>(msg.size())) {
    const ssize_t n = write(ready_fd, msg.data() + off, msg.size() - static_cast<size_t>(off));
    if (n <= 0) break;
    off += n;
  }
  close(ready_fd);
}

Result<void> write_pid_file(const std::string& path) {
  std::ofstream f(path, std::ios::trunc);
  if (!f) return Error{"pid-file = '" + path + "': cannot write: " + std::strerror(errno), "pid-file", path, {}};
  f << getpid() << "\n";
  if (!f) return Error{"pid-file = '" + path + "': write failed", "pid-file", path, {}};
  return {};
}

void remove_pid_file(const std::string& path) {
  if (!path.empty()) unlink(path.c_str());
}

}  // namespace tunesim::app
