#pragma once
// A request to the server as the user states it (kind and typed arguments), validated on the
// client before it is sent; shared by the subcommands and the script format. Kinds and ranges
// follow msgs/request_t.lcm.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <tunesim/request_t.hpp>

#include "sim_server/util/result.hpp"

namespace tunesim::cli {

// request_t.kind (its constants are the values).
enum class RequestKind : int32_t {
  Pause = tunesim::request_t::PAUSE,
  Play = tunesim::request_t::PLAY,
  Step = tunesim::request_t::STEP,
  SetRunMode = tunesim::request_t::SET_RUN_MODE,
  ResetCar = tunesim::request_t::RESET_CAR,
  GetTuning = tunesim::request_t::GET_TUNING,
  SetTuning = tunesim::request_t::SET_TUNING,
  GetStatus = tunesim::request_t::GET_STATUS,
  History = tunesim::request_t::HISTORY,
  Snapshot = tunesim::request_t::SNAPSHOT,
  Revert = tunesim::request_t::REVERT,
  Replay = tunesim::request_t::REPLAY,
  Takeover = tunesim::request_t::TAKEOVER,
  ClearHistory = tunesim::request_t::CLEAR_HISTORY,
  Save = tunesim::request_t::SAVE,
  Load = tunesim::request_t::LOAD,
  SetTuningValues = tunesim::request_t::SET_TUNING_VALUES,
  RunManoeuvre = tunesim::request_t::RUN_MANOEUVRE,
};
const char* to_string(RequestKind k);

struct RequestSpec {
  RequestKind kind = RequestKind::GetStatus;
  int64_t count = 0;        // Step
  int32_t mode = tunesim::request_t::MODE_REALTIME;  // SetRunMode: request_t::MODE_*
  double factor = 1.0;      // SetRunMode with Factor
  int64_t tick = 0;         // Revert
  int64_t from_tick = -1;   // Replay, -1 = current
  int64_t to_tick = -1;     // Replay, -1 = end of history
  std::string text;         // SetTuning (TOML), SetTuningValues (key=value lines), Save / Load file name, RunManoeuvre name
  bool overwrite = false;   // Save: replace an existing file of that name
};

// Parses a request written as words, e.g. {"step", "200"}, {"mode", "factor", "0.5"},
// {"tune", "suspension.damping_factor=0.4"}, {"tune-file", "x.toml"}, {"replay", "0", "500"},
// {"save", "lap.tsr", "--overwrite"}.
// The error names the word (field), the value and the allowed range or choices.
Result<RequestSpec> parse_request_words(const std::vector<std::string>& words);

// Helpers shared with the subcommands; each error names the field, the value and the range.
Result<int64_t> parse_int_field(const std::string& field, const std::string& text, int64_t min, int64_t max);
Result<double> parse_double_field(const std::string& field, const std::string& text);
Result<void> check_step_count(int64_t n);
Result<void> check_factor(double f);
// key=value pairs: each must contain '=' with a non-empty key; returned joined by newlines.
Result<std::string> join_key_values(const std::vector<std::string>& pairs);
// The whole file as text; the error names the path.
Result<std::string> read_text_file(const std::string& path);

}  // namespace tunesim::cli
