#include "clients/cli/script_format.hpp"

#include <filesystem>
#include <sstream>

namespace tunesim::cli {
namespace {

std::vector<std::string> split_words(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream ss(line);
  std::string w;
  while (ss >> w) out.push_back(w);
  return out;
}

// Strips an optional trailing "timeout S" pair; the error names the value.
Result<void> take_timeout(std::vector<std::string>& w, std::optional<double>& timeout) {
  if (w.size() >= 2 && w[w.size() - 2] == "timeout") {
    auto v = parse_double_field("timeout", w.back());
    if (!v) return v.error();
    if (*v <= 0)
      return Error{"timeout = " + w.back() + " out of range (0, inf) seconds", "timeout", w.back(), "(0, inf) s"};
    timeout = *v;
    w.resize(w.size() - 2);
  }
  return {};
}

}  // namespace

const char* to_string(CompareOp op) {
  switch (op) {
    case CompareOp::Less: return "<";
    case CompareOp::LessEqual: return "<=";
    case CompareOp::Greater: return ">";
    case CompareOp::GreaterEqual: return ">=";
    case CompareOp::Equal: return "==";
    case CompareOp::NotEqual: return "!=";
  }
  return "?";
}

bool compare(double a, CompareOp op, double b) {
  switch (op) {
    case CompareOp::Less: return a < b;
    case CompareOp::LessEqual: return a <= b;
    case CompareOp::Greater: return a > b;
    case CompareOp::GreaterEqual: return a >= b;
    case CompareOp::Equal: return a == b;
    case CompareOp::NotEqual: return a != b;
  }
  return false;
}

namespace {

// One non-empty line as a step; the error's message is without file:line.
Result<ScriptStep> parse_step(std::vector<std::string> w, const std::string& line, int line_no,
                              std::optional<int64_t>& last_at, const std::string& base_dir) {
  auto fail = [](const std::string& message) { return error(message); };
  ScriptStep step;
  step.line = line_no;
  if (w[0] == "at") {
    if (w.size() < 3) return fail("'at' needs a tick and a step, e.g. 'at 100 input throttle=1'");
    bool relative = w[1][0] == '+';
    auto t = parse_int_field("tick", relative ? w[1].substr(1) : w[1], 0, INT64_MAX / 2);
    if (!t) return t.error();
    int64_t tick = relative ? (last_at ? *last_at : 0) + *t : *t;
    if (last_at && tick < *last_at)
      return fail("tick = " + std::to_string(tick) + " is before the previous 'at' (" + std::to_string(*last_at) +
                  "); ticks must not decrease");
    step.at_tick = tick;
    last_at = tick;
    w.erase(w.begin(), w.begin() + 2);
  }
  const std::string verb = w[0];
  std::vector<std::string> args(w.begin() + 1, w.end());
  if (verb == "track") {
    if (args.size() != 1) return fail("'track' needs one path");
    step.kind = StepKind::Track;
    step.text = args[0];
  } else if (verb == "input") {
    if (args.empty()) return fail("'input' needs key=value pairs (throttle, brake, steer, handbrake, event)");
    step.kind = StepKind::Input;
    for (const std::string& a : args) {
      size_t eq = a.find('=');
      if (eq == std::string::npos) return fail("'" + a + "' is not of the form key=value");
      if (auto set = set_input_field(step.input, a.substr(0, eq), a.substr(eq + 1)); !set) return set.error();
    }
    if (auto checked = validate_input_spec(step.input); !checked) return checked.error();
  } else if (verb == "event") {
    if (args.empty()) return fail(std::string("'event' needs a name: ") + event_names_help());
    step.kind = StepKind::Event;
    for (const std::string& a : args) {
      auto code = event_code(a);
      if (!code) return fail("event = '" + a + "' is not one of " + event_names_help());
      step.input.events.push_back(*code);
    }
    if (auto checked = validate_input_spec(step.input); !checked) return checked.error();
  } else if (verb == "request") {
    if (args.size() >= 2 && args[0] == "tune-file" && !std::filesystem::path(args[1]).is_absolute())
      args[1] = (std::filesystem::path(base_dir) / args[1]).string();
    auto r = parse_request_words(args);
    if (!r) return r.error();
    step.kind = StepKind::Request;
    step.request = *r;
    step.request_words = args;
  } else if (verb == "wait") {
    if (args.size() < 2) return fail("'wait' needs 'ticks N' or 'seconds S'");
    if (auto t = take_timeout(args, step.timeout_s); !t) return t.error();
    if (args.size() != 2) return fail("'wait' needs 'ticks N [timeout S]' or 'seconds S'");
    if (args[0] == "ticks") {
      auto n = parse_int_field("ticks", args[1], 0, INT64_MAX / 2);
      if (!n) return n.error();
      step.kind = StepKind::WaitTicks;
      step.ticks = *n;
    } else if (args[0] == "seconds") {
      auto s = parse_double_field("seconds", args[1]);
      if (!s) return s.error();
      if (*s < 0 || *s > 3600) return fail("seconds = " + args[1] + " out of range [0, 3600]");
      step.kind = StepKind::WaitSeconds;
      step.seconds = *s;
    } else {
      return fail("wait unit = '" + args[0] + "' is not one of ticks, seconds");
    }
  } else if (verb == "drive") {
    if (auto t = take_timeout(args, step.timeout_s); !t) return t.error();
    if (args.size() == 1 && args[0] == "lap") {
      step.kind = StepKind::DriveLap;
    } else if (args.size() == 2 && args[0] == "ticks") {
      auto n = parse_int_field("ticks", args[1], 1, INT64_MAX / 2);
      if (!n) return n.error();
      step.kind = StepKind::DriveTicks;
      step.ticks = *n;
    } else {
      return fail("'drive' needs 'lap' or 'ticks N' (optionally followed by 'timeout S')");
    }
  } else if (verb == "summary") {
    if (!args.empty()) return fail("'summary' takes no arguments");
    step.kind = StepKind::Summary;
  } else if (verb == "expect") {
    if (args.size() != 3) return fail("'expect' needs FIELD OP VALUE, e.g. 'expect speed_m_per_s > 1'");
    step.kind = StepKind::Expect;
    step.text = args[0];
    const std::string& op = args[1];
    if (op == "<") step.op = CompareOp::Less;
    else if (op == "<=") step.op = CompareOp::LessEqual;
    else if (op == ">") step.op = CompareOp::Greater;
    else if (op == ">=") step.op = CompareOp::GreaterEqual;
    else if (op == "==") step.op = CompareOp::Equal;
    else if (op == "!=") step.op = CompareOp::NotEqual;
    else return fail("operator = '" + op + "' is not one of < <= > >= == !=");
    if (args[2] == "true" || args[2] == "false") {
      step.value = args[2] == "true" ? 1 : 0;
    } else {
      auto v = parse_double_field("value", args[2]);
      if (!v) return v.error();
      step.value = *v;
    }
  } else if (verb == "print") {
    step.kind = StepKind::Print;
    size_t pos = line.find("print");
    std::string t = line.substr(pos + 5);
    size_t b = t.find_first_not_of(" \t");
    step.text = b == std::string::npos ? "" : t.substr(b);
    size_t e = step.text.find_last_not_of(" \t\r");
    step.text = e == std::string::npos ? "" : step.text.substr(0, e + 1);
  } else {
    return fail("step = '" + verb + "' is not one of track, input, event, request, wait, drive, summary, expect, print");
  }
  return step;
}

}  // namespace

Result<Script> parse_script(const std::string& text, const std::string& origin, const std::string& base_dir) {
  Script script;
  script.origin = origin;
  std::istringstream in(text);
  std::string raw;
  int line_no = 0;
  std::optional<int64_t> last_at;
  std::vector<std::string> errors;  // every bad line is reported, not only the first
  while (std::getline(in, raw)) {
    ++line_no;
    size_t hash = raw.find('#');
    std::string line = hash == std::string::npos ? raw : raw.substr(0, hash);
    std::vector<std::string> w = split_words(line);
    if (w.empty()) continue;
    Result<ScriptStep> step = parse_step(std::move(w), line, line_no, last_at, base_dir);
    if (auto* e = step.if_error())
      errors.push_back(origin + ":" + std::to_string(line_no) + ": " + e->message);
    else
      script.steps.push_back(std::move(*step));
  }
  if (errors.empty()) return script;
  std::string all;
  for (const std::string& e : errors) all += (all.empty() ? "" : "\n") + e;
  return error(all);
}

Result<Script> load_script(const std::string& path) {
  auto text = read_text_file(path);
  if (!text) return text.error();
  std::filesystem::path base = std::filesystem::path(path).parent_path();
  return parse_script(*text, path, base.empty() ? "." : base.string());
}

}  // namespace tunesim::cli
