#pragma once
// The scripted client's text format (documented in clients/scripts/README.md): one step per
// line, optionally stamped `at TICK` (ticks since the script started, non-decreasing) or
// `at +N` (N ticks after the previous stamp). Parsing validates everything up front, so a bad
// script fails before anything is sent, with file:line and the offending word.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "clients/cli/input_spec.hpp"
#include "clients/cli/request_spec.hpp"

namespace tunesim::cli {

enum class StepKind {
  Track,        // track PATH: track file for the closed-loop driver
  Input,        // input throttle=X brake=X steer=X handbrake=X event=NAME[,NAME]
  Event,        // event NAME...
  Request,      // request WORDS... (see parse_request_words)
  WaitTicks,    // wait ticks N [timeout S]
  WaitSeconds,  // wait seconds S (wall clock)
  DriveLap,     // drive lap [timeout S]: closed loop until one lap is completed
  DriveTicks,   // drive ticks N [timeout S]: closed loop for N ticks
  Summary,      // summary: print the lap summary of the last drive
  Expect,       // expect FIELD OP VALUE: a check on the latest STATE (fails the script)
  Print,        // print TEXT
};

enum class CompareOp { Less, LessEqual, Greater, GreaterEqual, Equal, NotEqual };

struct ScriptStep {
  int line = 0;
  StepKind kind = StepKind::Print;
  std::optional<int64_t> at_tick;  // ticks since the script's origin tick
  std::string text;                // Track path, Print text, Expect field path
  InputSpec input;                 // Input, Event
  RequestSpec request;             // Request
  std::vector<std::string> request_words;
  int64_t ticks = 0;               // WaitTicks, DriveTicks
  double seconds = 0;              // WaitSeconds
  std::optional<double> timeout_s; // WaitTicks, DriveLap, DriveTicks
  CompareOp op = CompareOp::Equal; // Expect
  double value = 0;                // Expect
};

struct Script {
  std::string origin;  // file name, for messages
  std::vector<ScriptStep> steps;
};

// Parses script text. The error's message has one "origin:line: what" line per bad line (all of
// them, so that one --check run lists every mistake).
// Relative paths in `request tune-file` are resolved against base_dir.
Result<Script> parse_script(const std::string& text, const std::string& origin, const std::string& base_dir = ".");
Result<Script> load_script(const std::string& path);

const char* to_string(CompareOp op);
bool compare(double lhs, CompareOp op, double rhs);

}  // namespace tunesim::cli
