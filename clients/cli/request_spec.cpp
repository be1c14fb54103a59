#include "clients/cli/request_spec.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <tunesim/request_t.hpp>

#include "msgs/run_modes.hpp"

namespace tunesim::cli {

using R = tunesim::request_t;

const char* to_string(RequestKind k) {
  switch (k) {
    case RequestKind::Pause: return "pause";
    case RequestKind::Play: return "play";
    case RequestKind::Step: return "step";
    case RequestKind::SetRunMode: return "mode";
    case RequestKind::ResetCar: return "reset";
    case RequestKind::GetTuning: return "tune get";
    case RequestKind::SetTuning: return "tune set (file)";
    case RequestKind::GetStatus: return "status";
    case RequestKind::History: return "history";
    case RequestKind::Snapshot: return "snapshot";
    case RequestKind::Revert: return "revert";
    case RequestKind::Replay: return "replay";
    case RequestKind::Takeover: return "takeover";
    case RequestKind::ClearHistory: return "clear-history";
    case RequestKind::Save: return "save";
    case RequestKind::Load: return "load";
    case RequestKind::SetTuningValues: return "tune set (values)";
    case RequestKind::RunManoeuvre: return "manoeuvre";
  }
  return "unknown";
}

Result<int64_t> parse_int_field(const std::string& field, const std::string& text, int64_t min, int64_t max) {
  const std::string range = "[" + std::to_string(min) + ", " + std::to_string(max) + "]";
  errno = 0;
  char* end = nullptr;
  long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno == ERANGE)
    return Error{field + " = '" + text + "' is not an integer (allowed range " + range + ")", field, text, range};
  if (v < min || v > max) return Error{field + " = " + text + " out of range " + range, field, text, range};
  return static_cast<int64_t>(v);
}

Result<double> parse_double_field(const std::string& field, const std::string& text) {
  char* end = nullptr;
  double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0') return Error{field + " = '" + text + "' is not a number", field, text, "a number"};
  if (!std::isfinite(v)) return Error{field + " = " + text + " is not finite", field, text, "a finite number"};
  return v;
}

Result<void> check_step_count(int64_t n) {
  if (n < 1 || n > R::MAX_STEP_COUNT) {
    const std::string range = "[1, " + std::to_string(R::MAX_STEP_COUNT) + "]";
    return Error{"count = " + std::to_string(n) + " out of range " + range, "count", std::to_string(n), range};
  }
  return {};
}

Result<void> check_factor(double f) {
  if (!std::isfinite(f) || f < R::MIN_SPEED_FACTOR || f > R::MAX_SPEED_FACTOR) {
    std::ostringstream v, range;
    v << f;
    range << "[" << R::MIN_SPEED_FACTOR << ", " << R::MAX_SPEED_FACTOR << "]";
    return Error{"factor = " + v.str() + " out of range " + range.str(), "factor", v.str(), range.str()};
  }
  return {};
}

Result<std::string> join_key_values(const std::vector<std::string>& pairs) {
  if (pairs.empty()) return Error{"values: expected at least one key=value pair", "values", "", "key=value ..."};
  std::string out;
  for (const std::string& p : pairs) {
    size_t eq = p.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == p.size())
      return Error{"values: '" + p + "' is not of the form key=value", "values", p, "key=value"};
    if (!out.empty()) out += '\n';
    out += p;
  }
  return out;
}

Result<std::string> read_text_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return Error{"file = '" + path + "' cannot be read", "file", path, "a readable file"};
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

Result<RequestSpec> parse_request_words(const std::vector<std::string>& w) {
  if (w.empty())
    return error("request: missing name (pause, play, step N, mode realtime|max|factor X, reset, status, "
                 "tune-get, tune k=v..., tune-file PATH, history, snapshot, revert T, replay [F [T]], "
                 "takeover, clear-history, save PATH, load PATH, manoeuvre NAME)");
  RequestSpec r;
  const std::string& name = w[0];
  // The error when the word count is outside [lo, hi] arguments.
  auto nargs = [&](size_t lo, size_t hi) -> Result<void> {
    size_t n = w.size() - 1;
    if (n < lo || n > hi) {
      const std::string range = lo == hi ? std::to_string(lo) : std::to_string(lo) + ".." + std::to_string(hi);
      return Error{"request " + name + ": expected " + range + " argument(s), got " + std::to_string(n), name,
                   std::to_string(n), range};
    }
    return {};
  };
  auto simple = [&](RequestKind k) -> Result<RequestSpec> {
    if (auto n = nargs(0, 0); !n) return n.error();
    r.kind = k;
    return r;
  };
  if (name == "pause") return simple(RequestKind::Pause);
  if (name == "play") return simple(RequestKind::Play);
  if (name == "reset") return simple(RequestKind::ResetCar);
  if (name == "status") return simple(RequestKind::GetStatus);
  if (name == "tune-get") return simple(RequestKind::GetTuning);
  if (name == "history") return simple(RequestKind::History);
  if (name == "snapshot") return simple(RequestKind::Snapshot);
  if (name == "takeover") return simple(RequestKind::Takeover);
  if (name == "clear-history") return simple(RequestKind::ClearHistory);
  if (name == "step") {
    if (auto n = nargs(1, 1); !n) return n.error();
    auto n = parse_int_field("count", w[1], 1, R::MAX_STEP_COUNT);
    if (!n) return n.error();
    r.kind = RequestKind::Step;
    r.count = *n;
    return r;
  }
  if (name == "mode") {
    if (auto n = nargs(1, 2); !n) return n.error();
    r.kind = RequestKind::SetRunMode;
    const auto mode = msgs::run_mode_from_name(w[1]);
    if (mode && *mode != R::MODE_FACTOR && w.size() == 2) { r.mode = *mode; return r; }
    if (mode == R::MODE_FACTOR && w.size() == 3) {
      auto f = parse_double_field("factor", w[2]);
      if (!f) return f.error();
      if (auto checked = check_factor(*f); !checked) return checked.error();
      r.mode = *mode;
      r.factor = *f;
      return r;
    }
    return Error{"mode = '" + w[1] + "' is not one of realtime, max, factor X", "mode", w[1], "realtime, max, factor X"};
  }
  if (name == "tune") {
    std::vector<std::string> pairs(w.begin() + 1, w.end());
    auto text = join_key_values(pairs);
    if (!text) return text.error();
    r.kind = RequestKind::SetTuningValues;
    r.text = *text;
    return r;
  }
  if (name == "tune-file") {
    if (auto n = nargs(1, 1); !n) return n.error();
    auto text = read_text_file(w[1]);
    if (!text) return text.error();
    r.kind = RequestKind::SetTuning;
    r.text = *text;
    return r;
  }
  if (name == "revert") {
    if (auto n = nargs(1, 1); !n) return n.error();
    auto t = parse_int_field("tick", w[1], 0, INT64_MAX);
    if (!t) return t.error();
    r.kind = RequestKind::Revert;
    r.tick = *t;
    return r;
  }
  if (name == "replay") {
    if (auto n = nargs(0, 2); !n) return n.error();
    r.kind = RequestKind::Replay;
    if (w.size() >= 2) {
      auto f = parse_int_field("from_tick", w[1], -1, INT64_MAX);
      if (!f) return f.error();
      r.from_tick = *f;
    }
    if (w.size() >= 3) {
      auto t = parse_int_field("to_tick", w[2], -1, INT64_MAX);
      if (!t) return t.error();
      if (*t != -1 && r.from_tick >= 0 && *t <= r.from_tick) {
        const std::string range = "(from_tick = " + w[1] + ", end of history] (or -1)";
        return Error{"to_tick = " + w[2] + " out of range " + range, "to_tick", w[2], range};
      }
      r.to_tick = *t;
    }
    return r;
  }
  if (name == "save" || name == "load") {
    if (auto n = nargs(1, name == "save" ? 2 : 1); !n) return n.error();
    r.kind = name == "save" ? RequestKind::Save : RequestKind::Load;
    // A plain name inside the server's data directory (--data-dir); the server checks it.
    r.text = w[1];
    if (w.size() == 3) {
      if (w[2] != "--overwrite")
        return Error{"save: argument '" + w[2] + "' is not --overwrite", "save", w[2], "--overwrite"};
      r.overwrite = true;
    }
    return r;
  }
  if (name == "manoeuvre") {
    if (auto n = nargs(1, 1); !n) return n.error();
    r.kind = RequestKind::RunManoeuvre;
    r.text = w[1];  // a name in the server's data/manoeuvres; the server checks it
    return r;
  }
  return Error{"request = '" + name + "' is not a known request", "request", name, "a known request"};
}

}  // namespace tunesim::cli
