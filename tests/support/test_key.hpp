#pragma once
// One authentication key per test process, in a private temp directory (never the user's
// home): test daemons get it with --key-file, test clients sign with it. Removed at exit.
#include <stdlib.h>
#include <unistd.h>

#include <cstdio>
#include <string>

#include "sim_server/transport/auth.hpp"

namespace tunesim::testing {

inline const std::string& test_key_file() {
  static const std::string path = [] {
    char dir[] = "/tmp/tunesim-test-key-XXXXXX";
    if (!mkdtemp(dir)) {
      std::perror("mkdtemp");
      std::abort();
    }
    static std::string dir_path = dir;
    static std::string file = dir_path + "/key";
    if (auto key = transport::load_key_file(file, true); !key) {
      std::fprintf(stderr, "test key: %s\n", key.error().message.c_str());
      std::abort();
    }
    static const pid_t owner = getpid();
    std::atexit([] {
      if (getpid() != owner) return;  // a forked child exiting must not remove the parent's key
      ::unlink(file.c_str());
      ::rmdir(dir_path.c_str());
    });
    return file;
  }();
  return path;
}

inline const transport::AuthKey& test_key() {
  static const transport::AuthKey key = *transport::load_key_file(test_key_file(), false);
  return key;
}

}  // namespace tunesim::testing
