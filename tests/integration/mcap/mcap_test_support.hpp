#pragma once
// Reads an MCAP file with the Python `mcap` package of the project's venv (read_mcap.py) and
// returns its JSON summary (null, with the reason in a test failure, when it cannot run).
#include <sys/wait.h>

#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace tunesim::test {

inline nlohmann::json read_with_python(const std::string& mcap_path, const std::vector<std::string>& dump_topics = {}) {
  const std::string python = TUNESIM_VENV_PYTHON;
  if (::access(python.c_str(), X_OK) != 0) {
    ADD_FAILURE() << python << " is missing: run ./scripts/python_env.sh (test.sh does) before the tests";
    return nullptr;
  }
  std::string cmd = python + " " + TUNESIM_READ_MCAP_PY + " '" + mcap_path + "'";
  for (const auto& t : dump_topics) cmd += " --dump '" + t + "'";
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return nullptr;
  char buf[65536];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int status = ::pclose(p);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    ADD_FAILURE() << cmd << " failed (status " << status << ")";
    return nullptr;
  }
  return nlohmann::json::parse(out, nullptr, false);
}

}  // namespace tunesim::test
