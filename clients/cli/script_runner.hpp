#pragma once
// Plays a parsed Script against a server through a Client: waits for `at` ticks on STATE,
// sends inputs / requests (with retry), waits, checks `expect`, and runs closed-loop `drive`
// steps with the PathFollower on each STATE received, accumulating a LapSummary.
#include <functional>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "clients/cli/client.hpp"
#include "clients/cli/lap_summary.hpp"
#include "clients/cli/script_format.hpp"

namespace tunesim::cli {

struct ScriptRunOptions {
  std::string track_override;   // --track: replaces the script's `track` line
  std::string script_dir = ".";  // for resolving relative track paths
  bool echo = true;              // print one line per step on stdout (text mode)
  double drive_timeout_s = 600;  // default bound of a drive step
};

struct ScriptRunResult {
  bool ok = false;
  std::string error;       // "origin:line: what" of the failed step
  int exit_code = 0;       // ExitCode
  nlohmann::json steps = nlohmann::json::array();
  nlohmann::json summaries = nlohmann::json::array();
  int64_t origin_tick = 0;
  int64_t end_tick = 0;
};

ScriptRunResult run_script(const Script& script, Client& client, const ScriptRunOptions& opts);

// Finds a file given relative to the working directory, the script's directory, or the source
// tree (in that order); returns the path as given when none exists.
std::string resolve_data_path(const std::string& path, const std::string& script_dir);

}  // namespace tunesim::cli
