#pragma once
// Reads an MCAP file with the Python `mcap` package of the project's venv (read_mcap.py) and
// returns its JSON summary, its foxglove.* channels also checked against Foxglove's own schemas
// (null, with the reason in a test failure, when it cannot run).
#include <unistd.h>

#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/child_process.hpp"

namespace tunesim::test {

inline nlohmann::json read_with_python(const std::string& mcap_path, const std::vector<std::string>& dump_topics = {}) {
  const std::string python = TUNESIM_VENV_PYTHON;
  if (::access(python.c_str(), X_OK) != 0) {
    ADD_FAILURE() << python << " is missing: run ./scripts/python_env.sh (test.sh does) before the tests";
    return nullptr;
  }
  // Foxglove's own schemas, installed by scripts/web_deps.sh (test.sh runs it first).
  const std::string official = TUNESIM_FOXGLOVE_JSONSCHEMA;
  if (::access(official.c_str(), R_OK) != 0) {
    ADD_FAILURE() << official << " is missing: run ./scripts/web_deps.sh (test.sh does) before the tests";
    return nullptr;
  }
  std::vector<std::string> argv = {python, TUNESIM_READ_MCAP_PY, mcap_path, "--official-schemas", official};
  for (const auto& t : dump_topics) argv.insert(argv.end(), {"--dump", t});
  const ProcessResult r = run_process(argv);
  if (r.exit_code != 0) {
    ADD_FAILURE() << "read_mcap.py " << mcap_path << " failed (exit " << r.exit_code << "): " << r.err << r.error;
    return nullptr;
  }
  return nlohmann::json::parse(r.out, nullptr, false);
}

}  // namespace tunesim::test
