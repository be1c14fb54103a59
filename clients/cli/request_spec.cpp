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

std::optional<int64_t> parse_int_field(const std::string& field, const std::string& text, int64_t min,
                                       int64_t max, std::string* error) {
  errno = 0;
  char* end = nullptr;
  long long v = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno == ERANGE) {
    *error = field + " = '" + text + "' is not an integer (allowed range [" + std::to_string(min) + ", " +
             std::to_string(max) + "])";
    return std::nullopt;
  }
  if (v < min || v > max) {
    *error = field + " = " + text + " out of range [" + std::to_string(min) + ", " + std::to_string(max) + "]";
    return std::nullopt;
  }
  return static_cast<int64_t>(v);
}

std::optional<double> parse_double_field(const std::string& field, const std::string& text, std::string* error) {
  char* end = nullptr;
  double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0') {
    *error = field + " = '" + text + "' is not a number";
    return std::nullopt;
  }
  if (!std::isfinite(v)) {
    *error = field + " = " + text + " is not finite";
    return std::nullopt;
  }
  return v;
}

std::string check_step_count(int64_t n) {
  if (n < 1 || n > R::MAX_STEP_COUNT)
    return "count = " + std::to_string(n) + " out of range [1, " + std::to_string(R::MAX_STEP_COUNT) + "]";
  return {};
}

std::string check_factor(double f) {
  if (!std::isfinite(f) || f < R::MIN_SPEED_FACTOR || f > R::MAX_SPEED_FACTOR) {
    std::ostringstream s;
    s << "factor = " << f << " out of range [" << R::MIN_SPEED_FACTOR << ", " << R::MAX_SPEED_FACTOR << "]";
    return s.str();
  }
  return {};
}

std::optional<std::string> join_key_values(const std::vector<std::string>& pairs, std::string* error) {
  if (pairs.empty()) {
    *error = "values: expected at least one key=value pair";
    return std::nullopt;
  }
  std::string out;
  for (const std::string& p : pairs) {
    size_t eq = p.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == p.size()) {
      *error = "values: '" + p + "' is not of the form key=value";
      return std::nullopt;
    }
    if (!out.empty()) out += '\n';
    out += p;
  }
  return out;
}

std::optional<std::string> read_text_file(const std::string& path, std::string* error) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    *error = "file = '" + path + "' cannot be read";
    return std::nullopt;
  }
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::optional<RequestSpec> parse_request_words(const std::vector<std::string>& w, std::string* error) {
  if (w.empty()) {
    *error = "request: missing name (pause, play, step N, mode realtime|max|factor X, reset, status, "
             "tune-get, tune k=v..., tune-file PATH, history, snapshot, revert T, replay [F [T]], "
             "takeover, clear-history, save PATH, load PATH, manoeuvre NAME)";
    return std::nullopt;
  }
  RequestSpec r;
  const std::string& name = w[0];
  auto nargs = [&](size_t lo, size_t hi) {
    size_t n = w.size() - 1;
    if (n < lo || n > hi) {
      *error = "request " + name + ": expected " + (lo == hi ? std::to_string(lo) : std::to_string(lo) + ".." + std::to_string(hi)) +
               " argument(s), got " + std::to_string(n);
      return false;
    }
    return true;
  };
  auto simple = [&](RequestKind k) -> std::optional<RequestSpec> {
    if (!nargs(0, 0)) return std::nullopt;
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
    if (!nargs(1, 1)) return std::nullopt;
    auto n = parse_int_field("count", w[1], 1, R::MAX_STEP_COUNT, error);
    if (!n) return std::nullopt;
    r.kind = RequestKind::Step;
    r.count = *n;
    return r;
  }
  if (name == "mode") {
    if (!nargs(1, 2)) return std::nullopt;
    r.kind = RequestKind::SetRunMode;
    const auto mode = msgs::run_mode_from_name(w[1]);
    if (mode && *mode != R::MODE_FACTOR && w.size() == 2) { r.mode = *mode; return r; }
    if (mode == R::MODE_FACTOR && w.size() == 3) {
      auto f = parse_double_field("factor", w[2], error);
      if (!f) return std::nullopt;
      std::string e = check_factor(*f);
      if (!e.empty()) { *error = e; return std::nullopt; }
      r.mode = *mode;
      r.factor = *f;
      return r;
    }
    *error = "mode = '" + w[1] + "' is not one of realtime, max, factor X";
    return std::nullopt;
  }
  if (name == "tune") {
    std::vector<std::string> pairs(w.begin() + 1, w.end());
    auto text = join_key_values(pairs, error);
    if (!text) return std::nullopt;
    r.kind = RequestKind::SetTuningValues;
    r.text = *text;
    return r;
  }
  if (name == "tune-file") {
    if (!nargs(1, 1)) return std::nullopt;
    auto text = read_text_file(w[1], error);
    if (!text) return std::nullopt;
    r.kind = RequestKind::SetTuning;
    r.text = *text;
    return r;
  }
  if (name == "revert") {
    if (!nargs(1, 1)) return std::nullopt;
    auto t = parse_int_field("tick", w[1], 0, INT64_MAX, error);
    if (!t) return std::nullopt;
    r.kind = RequestKind::Revert;
    r.tick = *t;
    return r;
  }
  if (name == "replay") {
    if (!nargs(0, 2)) return std::nullopt;
    r.kind = RequestKind::Replay;
    if (w.size() >= 2) {
      auto f = parse_int_field("from_tick", w[1], -1, INT64_MAX, error);
      if (!f) return std::nullopt;
      r.from_tick = *f;
    }
    if (w.size() >= 3) {
      auto t = parse_int_field("to_tick", w[2], -1, INT64_MAX, error);
      if (!t) return std::nullopt;
      if (*t != -1 && r.from_tick >= 0 && *t <= r.from_tick) {
        *error = "to_tick = " + w[2] + " out of range (from_tick = " + w[1] + ", end of history] (or -1)";
        return std::nullopt;
      }
      r.to_tick = *t;
    }
    return r;
  }
  if (name == "save" || name == "load") {
    if (!nargs(1, name == "save" ? 2 : 1)) return std::nullopt;
    r.kind = name == "save" ? RequestKind::Save : RequestKind::Load;
    // A plain name inside the server's data directory (--data-dir); the server checks it.
    r.text = w[1];
    if (w.size() == 3) {
      if (w[2] != "--overwrite") {
        *error = "save: argument '" + w[2] + "' is not --overwrite";
        return std::nullopt;
      }
      r.overwrite = true;
    }
    return r;
  }
  if (name == "manoeuvre") {
    if (!nargs(1, 1)) return std::nullopt;
    r.kind = RequestKind::RunManoeuvre;
    r.text = w[1];  // a name in the server's data/manoeuvres; the server checks it
    return r;
  }
  *error = "request = '" + name + "' is not a known request";
  return std::nullopt;
}

}  // namespace tunesim::cli
