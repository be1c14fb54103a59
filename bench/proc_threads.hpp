#pragma once
// Per-thread CPU of another process from /proc (Linux): a snapshot of every thread's name,
// scheduling policy, CPU time, time spent waiting on a run queue (schedstat) and context switches,
// and the difference of two snapshots per second of wall time. Benchmarks use it to say which
// thread of the daemon costs what while it works.
#include <sys/types.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <dirent.h>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace tunesim::bench {

struct ThreadSample {
  std::string name;
  int policy = 0;             // 0 SCHED_OTHER, 1 FIFO, 2 RR, 3 BATCH, 5 IDLE
  double cpu_ns = 0;          // schedstat: time on a CPU
  double wait_ns = 0;         // schedstat: time runnable but waiting for a CPU
  double voluntary = 0, involuntary = 0;  // context switches
};

inline std::map<int, ThreadSample> sample_threads(pid_t pid) {
  std::map<int, ThreadSample> out;
  const std::string base = "/proc/" + std::to_string(pid) + "/task";
  DIR* d = opendir(base.c_str());
  if (!d) return out;
  while (dirent* e = readdir(d)) {
    const int tid = std::atoi(e->d_name);
    if (tid <= 0) continue;
    const std::string dir = base + "/" + e->d_name;
    ThreadSample s;
    std::ifstream(dir + "/comm") >> s.name;
    std::string stat;
    std::getline(std::ifstream(dir + "/stat"), stat);
    if (const auto close = stat.rfind(')'); close != std::string::npos) {
      std::istringstream fields(stat.substr(close + 2));
      std::string f;
      for (int i = 3; i <= 41 && fields >> f; ++i)
        if (i == 41) s.policy = std::atoi(f.c_str());
    }
    std::ifstream(dir + "/schedstat") >> s.cpu_ns >> s.wait_ns;
    std::ifstream status(dir + "/status");
    for (std::string line; std::getline(status, line);) {
      if (line.rfind("voluntary_ctxt_switches:", 0) == 0) s.voluntary = std::atof(line.c_str() + 24);
      if (line.rfind("nonvoluntary_ctxt_switches:", 0) == 0) s.involuntary = std::atof(line.c_str() + 27);
    }
    out[tid] = s;
  }
  closedir(d);
  return out;
}

// The threads of pid and of its child processes (the daemon's renderer process), the children's
// named "<process>/<thread>", e.g. "tunesim-rendere/llvmpipe-0".
inline std::map<int, ThreadSample> sample_threads_with_children(pid_t pid) {
  std::map<int, ThreadSample> out = sample_threads(pid);
  std::vector<pid_t> children;
  for (const auto& [tid, s] : out) {
    std::ifstream f("/proc/" + std::to_string(pid) + "/task/" + std::to_string(tid) + "/children");
    for (pid_t c; f >> c;) children.push_back(c);
  }
  for (pid_t c : children) {
    std::string process;
    std::ifstream("/proc/" + std::to_string(c) + "/comm") >> process;
    for (auto& [tid, s] : sample_threads(c)) {
      s.name = process + "/" + s.name;
      out[tid] = s;
    }
  }
  return out;
}

struct ThreadRate {
  int tid = 0;
  std::string name;
  int policy = 0;
  double cpu_ms_per_s = 0, wait_ms_per_s = 0, voluntary_per_s = 0, involuntary_per_s = 0;
};

// Threads alive in both snapshots, busiest first.
inline std::vector<ThreadRate> thread_rates(const std::map<int, ThreadSample>& a, const std::map<int, ThreadSample>& b,
                                            double seconds) {
  std::vector<ThreadRate> out;
  for (const auto& [tid, s1] : b) {
    auto it = a.find(tid);
    if (it == a.end() || seconds <= 0) continue;
    const ThreadSample& s0 = it->second;
    out.push_back({tid, s1.name, s1.policy, (s1.cpu_ns - s0.cpu_ns) / 1e6 / seconds,
                   (s1.wait_ns - s0.wait_ns) / 1e6 / seconds, (s1.voluntary - s0.voluntary) / seconds,
                   (s1.involuntary - s0.involuntary) / seconds});
  }
  std::sort(out.begin(), out.end(), [](const ThreadRate& x, const ThreadRate& y) { return x.cpu_ms_per_s > y.cpu_ms_per_s; });
  return out;
}

inline const char* policy_name(int p) {
  switch (p) {
    case 0: return "other";
    case 1: return "fifo";
    case 2: return "rr";
    case 3: return "batch";
    case 5: return "idle";
    default: return "?";
  }
}

}  // namespace tunesim::bench
