#pragma once
// Helpers for the data-directory and journal tests: a private temp directory, a directory's
// listing with every file's bytes (to prove nothing outside the data directory changed), and a
// watch that measures the longest stretch without a STATE message while requests run.
#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>

#include "../server/server_harness.hpp"

namespace tunesim::testing {

// mkdtemp under /tmp; removed with everything in it at destruction.
class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/tunesim-files-test-XXXXXX";
    const char* p = ::mkdtemp(tmpl);
    path_ = p ? p : "";
  }
  ~TempDir() {
    std::error_code ec;  // a destructor must not throw; what cannot be removed stays
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }
  std::string operator/(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

inline std::string read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

inline void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << bytes;
}

// name -> "link:target" / "file:bytes" / "dir" / "other", recursively, links not followed.
inline std::map<std::string, std::string> tree(const std::string& dir, const std::string& prefix = "") {
  std::map<std::string, std::string> out;
  DIR* d = ::opendir(dir.c_str());
  if (!d) return out;
  while (dirent* e = ::readdir(d)) {
    const std::string n = e->d_name;
    if (n == "." || n == "..") continue;
    const std::string full = dir + "/" + n;
    struct stat st {};
    if (::lstat(full.c_str(), &st) != 0) continue;
    if (S_ISLNK(st.st_mode)) {
      char buf[4096];
      const ssize_t len = ::readlink(full.c_str(), buf, sizeof buf);
      out[prefix + n] = "link:" + std::string(buf, len > 0 ? size_t(len) : 0);
    } else if (S_ISREG(st.st_mode)) {
      out[prefix + n] = "file:" + read_bytes(full);
    } else if (S_ISDIR(st.st_mode)) {
      out[prefix + n] = "dir";
      for (auto& [k, v] : tree(full, prefix + n + "/")) out[k] = v;
    } else {
      out[prefix + n] = "other";
    }
  }
  ::closedir(d);
  return out;
}

// Samples the client's STATE count every 2 ms on a thread; longest_gap() is the longest time
// without a new STATE since start (the daemon publishes STATE at 100 Hz while playing).
class StateWatch {
 public:
  explicit StateWatch(TestClient& c) : c_(c) {
    thread_ = std::thread([this] {
      size_t last = c_.count(c_.states_);
      auto last_change = Clock::now();
      while (!stop_) {
        std::this_thread::sleep_for(2ms);
        const size_t n = c_.count(c_.states_);
        const auto now = Clock::now();
        if (n != last) {
          last = n;
          last_change = now;
        }
        const auto gap = std::chrono::duration_cast<std::chrono::milliseconds>(now - last_change).count();
        if (gap > longest_) longest_ = gap;
      }
    });
  }
  ~StateWatch() { stop(); }
  void stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  int64_t longest_gap_ms() const { return longest_; }

 private:
  TestClient& c_;
  std::atomic<bool> stop_{false};
  std::atomic<int64_t> longest_{0};
  std::thread thread_;
};

}  // namespace tunesim::testing
