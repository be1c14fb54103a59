#pragma once
// A fresh authentication key in a private temp directory for a bench's own daemon (so a bench
// never touches the user's key); removed at exit.
#include <stdlib.h>
#include <unistd.h>

#include <cstdio>
#include <string>

#include "sim_server/transport/auth.hpp"

namespace tunesim::bench {

inline const std::string& bench_key_file() {
  static const std::string path = [] {
    char dir[] = "/tmp/tunesim-bench-key-XXXXXX";
    static std::string dir_path = mkdtemp(dir) ? dir : "";
    static std::string file = dir_path + "/key";
    auto key = dir_path.empty() ? Result<transport::AuthKey>(error("mkdtemp failed")) : transport::load_key_file(file, true);
    if (!key) {
      std::fprintf(stderr, "bench key: %s\n", key.error().message.c_str());
      std::exit(1);
    }
    static const pid_t owner = getpid();
    std::atexit([] {
      if (getpid() != owner) return;
      ::unlink(file.c_str());
      ::rmdir(dir_path.c_str());
    });
    return file;
  }();
  return path;
}

inline transport::AuthKey load_bench_key(const std::string& path) {
  auto key = transport::load_key_file(path, false);
  if (!key) {
    std::fprintf(stderr, "bench key: %s\n", key.error().message.c_str());
    std::exit(1);
  }
  return *key;
}

}  // namespace tunesim::bench
