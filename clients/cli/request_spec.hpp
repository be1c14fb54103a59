#pragma once
// A request to the server as the user states it (kind and typed arguments), validated on the
// client before it is sent; shared by the subcommands and the script format. Kinds and ranges
// follow msgs/request_t.lcm.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace tunesim::cli {

enum class RequestKind : int32_t {
  Pause = 1, Play = 2, Step = 3, SetRunMode = 4, ResetCar = 5, GetTuning = 6, SetTuning = 7,
  GetStatus = 8, History = 9, Snapshot = 10, Revert = 11, Replay = 12, Takeover = 13,
  ClearHistory = 14, Save = 15, Load = 16, SetTuningValues = 17, RunManoeuvre = 18,
};
const char* to_string(RequestKind k);

enum class RunModeArg : int32_t { RealTime = 0, Factor = 1, Max = 2 };

constexpr int64_t kStepCountMin = 1, kStepCountMax = 1000000;
constexpr double kFactorMin = 0.01, kFactorMax = 100.0;  // factor in [0.01, 100]

struct RequestSpec {
  RequestKind kind = RequestKind::GetStatus;
  int64_t count = 0;        // Step
  int32_t mode = 0;         // SetRunMode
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
std::optional<RequestSpec> parse_request_words(const std::vector<std::string>& words, std::string* error);

// Helpers shared with the subcommands; each error names the field, the value and the range.
std::optional<int64_t> parse_int_field(const std::string& field, const std::string& text, int64_t min,
                                       int64_t max, std::string* error);
std::optional<double> parse_double_field(const std::string& field, const std::string& text, std::string* error);
std::string check_step_count(int64_t n);
std::string check_factor(double f);
// key=value pairs: each must contain '=' with a non-empty key; returned joined by newlines.
std::optional<std::string> join_key_values(const std::vector<std::string>& pairs, std::string* error);
// The whole file as text; error names the path.
std::optional<std::string> read_text_file(const std::string& path, std::string* error);

}  // namespace tunesim::cli
