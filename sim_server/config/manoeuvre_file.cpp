#include "sim_server/config/manoeuvre_file.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "sim_server/study/metric_names.hpp"
#include "sim_server/config/toml_document.hpp"
#include "sim_server/tuning/parameter_table.hpp"

namespace tunesim {
namespace {

// First problem wins; every message is "origin:line: what".
struct Reader {
  const std::string& origin;
  std::string error;

  bool fail(const toml::node* at, const std::string& msg) {
    if (error.empty()) {
      const int line = at ? static_cast<int>(at->source().begin.line) : 0;
      error = origin + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + msg;
    }
    return false;
  }
  bool number(const toml::table& t, const std::string& where, const char* key, double lo, double hi, double& out,
              bool required = false) {
    const toml::node* node = t.get(key);
    if (!node) return required ? fail(&t, where + key + " is missing (allowed range [" + format_number(lo) + ", " + format_number(hi) + "])") : true;
    std::optional<double> v = node->value<double>();
    if (!v || node->is_boolean()) return fail(node, where + key + " must be a number in [" + format_number(lo) + ", " + format_number(hi) + "]");
    if (!std::isfinite(*v) || *v < lo || *v > hi)
      return fail(node, where + key + " = " + format_number(*v) + " is outside the allowed range [" + format_number(lo) + ", " +
                            format_number(hi) + "]");
    out = *v;
    return true;
  }
  bool boolean(const toml::table& t, const std::string& where, const char* key, bool& out) {
    const toml::node* node = t.get(key);
    if (!node) return true;
    if (!node->is_boolean()) return fail(node, where + key + " must be true or false");
    out = node->as_boolean()->get();
    return true;
  }
  // A string key whose value must be one of `allowed`; returns the index, or -1 (default) when missing.
  int choice(const toml::table& t, const std::string& where, const char* key, const std::vector<std::string>& allowed) {
    const toml::node* node = t.get(key);
    if (!node) return -1;
    std::string all;
    for (const auto& a : allowed) all += (all.empty() ? "" : ", ") + ("\"" + a + "\"");
    if (!node->is_string()) return fail(node, where + key + " must be one of " + all), -1;
    const std::string v = node->as_string()->get();
    for (size_t i = 0; i < allowed.size(); ++i)
      if (allowed[i] == v) return static_cast<int>(i);
    fail(node, where + key + " = \"" + v + "\" is not allowed: must be one of " + all);
    return -1;
  }
  bool string(const toml::table& t, const std::string& where, const char* key, std::string& out, size_t max_chars) {
    const toml::node* node = t.get(key);
    if (!node) return true;
    if (!node->is_string()) return fail(node, where + key + " must be a string");
    out = node->as_string()->get();
    if (out.size() > max_chars)
      return fail(node, where + key + " is " + std::to_string(out.size()) + " characters long: allowed 0.." + std::to_string(max_chars));
    return true;
  }
  const toml::table* table(const toml::table& t, const char* key) {
    const toml::node* node = t.get(key);
    if (!node) return nullptr;
    if (!node->is_table()) return fail(node, std::string(key) + " must be a table ([" + key + "])"), nullptr;
    return node->as_table();
  }
  void only_keys(const toml::table& t, const std::string& where, const std::set<std::string>& allowed) {
    for (const auto& [k, v] : t) {
      if (allowed.count(std::string(k.str()))) continue;
      std::string all;
      for (const auto& a : allowed) all += (all.empty() ? "" : ", ") + a;
      fail(&v, "unknown key " + where + std::string(k.str()) + " (allowed: " + all + ")");
    }
  }
};

bool valid_track_name(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  return true;
}

}  // namespace

bool is_manoeuvre_name(const std::string& name) { return valid_track_name(name); }

Result<Manoeuvre> parse_manoeuvre_toml(const std::string& text, const std::string& origin,
                                                                 const std::string& base_dir) {
  Result<toml::table> document = parse_toml_document(text, origin);
  if (!document) return document.error();
  const toml::table& root = *document;
  Reader r{origin, {}};
  Manoeuvre m;
  r.only_keys(root, "", {"name", "description", "track", "metrics", "start", "driver", "input", "stop", "measure"});
  r.string(root, "", "name", m.name, 64);
  r.string(root, "", "description", m.description, 1000);
  if (!root.get("track")) r.fail(&root, "track is missing (a track name in data/tracks, e.g. \"gym\", or a path ending in .toml)");
  r.string(root, "", "track", m.track, 1000);
  if (r.error.empty()) {
    const bool is_path = m.track.size() > 5 && m.track.compare(m.track.size() - 5, 5, ".toml") == 0;
    if (!is_path && !valid_track_name(m.track))
      r.fail(root.get("track"), "track = \"" + m.track + "\" is not allowed: a name of 1..64 characters of [A-Za-z0-9_-] or a path ending in .toml");
    m.track_path = is_path ? (std::filesystem::path(base_dir) / m.track).string()
                           : (std::filesystem::path(base_dir) / ".." / "tracks" / (m.track + ".toml")).string();
  }

  if (const toml::table* s = r.table(root, "start")) {
    r.only_keys(*s, "start.", {"at", "u_m", "v_m", "raise_m", "extend_m", "speed_m_per_s", "design_speed_multiple", "match_curvature"});
    const int at = r.choice(*s, "start.", "at", {"track_start", "centreline"});
    if (at == 1) m.start.at = StartAt::Centreline;
    if (m.start.at == StartAt::TrackStart && (s->get("u_m") || s->get("v_m")))
      r.fail(s->get("u_m") ? s->get("u_m") : s->get("v_m"), "start.u_m / start.v_m need start.at = \"centreline\"");
    r.number(*s, "start.", "u_m", -1e6, 1e6, m.start.u_m);
    r.number(*s, "start.", "v_m", -50, 50, m.start.v_m);
    r.number(*s, "start.", "raise_m", 0, 1, m.start.raise_m);
    r.number(*s, "start.", "extend_m", 0, 1, m.start.extend_m);
    r.number(*s, "start.", "speed_m_per_s", 0, 100, m.start.speed_m_per_s);
    r.number(*s, "start.", "design_speed_multiple", 0, 5, m.start.design_speed_multiple);
    if (s->get("speed_m_per_s") && s->get("design_speed_multiple"))
      r.fail(s->get("design_speed_multiple"), "start.speed_m_per_s and start.design_speed_multiple exclude each other");
    r.boolean(*s, "start.", "match_curvature", m.start.match_curvature);
  }
  if (const toml::table* d = r.table(root, "driver")) {
    r.only_keys(*d, "driver.", {"mode", "target_speed_m_per_s", "max_lateral_accel_m_per_s2", "speed_gain"});
    const int mode = r.choice(*d, "driver.", "mode", {"inputs", "hold_speed", "path_follower"});
    if (mode >= 0) m.driver.mode = static_cast<DriverMode>(mode);
    r.number(*d, "driver.", "target_speed_m_per_s", 0, 100, m.driver.target_speed_m_per_s);
    r.number(*d, "driver.", "max_lateral_accel_m_per_s2", 0.1, 1000, m.driver.max_lateral_accel_m_per_s2);
    r.number(*d, "driver.", "speed_gain", 0.01, 100, m.driver.speed_gain);
  }
  if (const toml::node* in = root.get("input")) {
    const toml::array* arr = in->as_array();
    if (!arr) r.fail(in, "input must be an array of tables ([[input]])");
    for (size_t i = 0; arr && i < arr->size(); ++i) {
      const toml::node& node = (*arr)[i];
      const std::string where = "input[" + std::to_string(i) + "].";
      if (!node.is_table()) { r.fail(&node, "input[" + std::to_string(i) + "] must be a table"); continue; }
      const toml::table& t = *node.as_table();
      r.only_keys(t, where, {"at_s", "throttle", "brake", "steer", "handbrake", "shape"});
      InputKey k;
      if (!m.inputs.empty()) k.values = m.inputs.back().values;  // a key changes what it names
      r.number(t, where, "at_s", 0, 3600, k.at_s, true);
      r.number(t, where, "throttle", 0, 1, k.values.throttle);
      r.number(t, where, "brake", 0, 1, k.values.brake);
      r.number(t, where, "steer", -1, 1, k.values.steer);
      r.number(t, where, "handbrake", 0, 1, k.values.handbrake);
      k.linear = r.choice(t, where, "shape", {"step", "linear"}) == 1;
      if (!m.inputs.empty() && k.at_s <= m.inputs.back().at_s && r.error.empty())
        r.fail(t.get("at_s"), where + "at_s = " + format_number(k.at_s) + " is outside the allowed range (" +
                                  format_number(m.inputs.back().at_s) + ", 3600]: keys are in strictly increasing time");
      m.inputs.push_back(k);
    }
  }
  if (const toml::table* s = r.table(root, "stop")) {
    r.only_keys(*s, "stop.", {"duration_s", "lap_completed", "speed_above_m_per_s", "speed_below_m_per_s"});
    r.number(*s, "stop.", "duration_s", 0.001, 3600, m.stop.duration_s, true);
    r.boolean(*s, "stop.", "lap_completed", m.stop.lap_completed);
    r.number(*s, "stop.", "speed_above_m_per_s", 0, 100, m.stop.speed_above_m_per_s);
    r.number(*s, "stop.", "speed_below_m_per_s", 0, 100, m.stop.speed_below_m_per_s);
    if (m.stop.lap_completed && m.driver.mode != DriverMode::PathFollower)
      r.fail(s->get("lap_completed"), "stop.lap_completed = true needs driver.mode = \"path_follower\"");
  } else {
    r.fail(&root, "[stop] is missing (it needs at least duration_s, allowed range [0.001, 3600])");
  }
  if (const toml::table* s = r.table(root, "measure")) {
    r.only_keys(*s, "measure.", {"from_s", "band_m", "final_window_s", "target_speed_m_per_s", "step_s",
                                 "wheelspin_slip_ratio", "lockup_slip_ratio"});
    r.number(*s, "measure.", "from_s", 0, m.stop.duration_s, m.measure.from_s);
    r.number(*s, "measure.", "band_m", 1e-6, 1, m.measure.band_m);
    r.number(*s, "measure.", "final_window_s", 0.001, m.stop.duration_s, m.measure.final_window_s);
    r.number(*s, "measure.", "target_speed_m_per_s", 0.1, 100, m.measure.target_speed_m_per_s);
    r.number(*s, "measure.", "step_s", 0, m.stop.duration_s, m.measure.step_s);
    r.number(*s, "measure.", "wheelspin_slip_ratio", 0.001, 10, m.measure.wheelspin_slip_ratio);
    r.number(*s, "measure.", "lockup_slip_ratio", -1, -0.001, m.measure.lockup_slip_ratio);
  }
  const toml::node* metrics = root.get("metrics");
  if (!metrics) {
    r.fail(&root, "metrics is missing (a list of metric names; tunesim-eval --list-metrics shows them)");
  } else if (const toml::array* arr = metrics->as_array()) {
    if (arr->empty()) r.fail(metrics, "metrics = [] is empty: name 1.." + std::to_string(kMetricInfos.size()) + " metrics");
    for (size_t i = 0; i < arr->size(); ++i) {
      const toml::node& n = (*arr)[i];
      const std::string v = n.value_or(std::string());
      if (!n.is_string() || !is_metric_name(v)) {
        r.fail(&n, "metrics[" + std::to_string(i) + "] = \"" + v + "\" is not a known metric (tunesim-eval --list-metrics names them)");
        break;
      }
      for (const auto& seen : m.metrics)
        if (seen == v) r.fail(&n, "metrics[" + std::to_string(i) + "] = \"" + v + "\" is listed twice");
      m.metrics.push_back(v);
    }
  } else {
    r.fail(metrics, "metrics must be a list of metric names");
  }
  if (!r.error.empty()) return error(r.error);
  if (m.name.empty()) m.name = std::filesystem::path(origin).stem().string();
  return m;
}

Result<Manoeuvre> load_manoeuvre_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return error(path + ": cannot open manoeuvre file");
  // Refuse an oversized file before reading it.
  std::error_code ec;
  const uintmax_t size = std::filesystem::file_size(path, ec);
  if (!ec && size > (1u << 20)) return error(path + ": " + std::to_string(size) + " bytes: allowed at most 1048576");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  if (text.size() > 1 << 20) return error(path + ": " + std::to_string(text.size()) + " bytes: allowed at most 1048576");
  return parse_manoeuvre_toml(text, path, std::filesystem::path(path).parent_path().string());
}

Result<std::string> resolve_manoeuvre(const std::string& name_or_path, const std::string& manoeuvre_dir) {
  std::error_code ec;
  if (name_or_path.find('/') != std::string::npos || name_or_path.find(".toml") != std::string::npos) {
    if (std::filesystem::is_regular_file(name_or_path, ec)) return name_or_path;
    return error(name_or_path + ": no such manoeuvre file");
  }
  if (!is_manoeuvre_name(name_or_path))
    return error("manoeuvre \"" + name_or_path + "\" is not allowed: a name of 1..64 characters of [A-Za-z0-9_-] (a file NAME.toml in " + manoeuvre_dir + ") or a path");
  const std::string path = (std::filesystem::path(manoeuvre_dir) / (name_or_path + ".toml")).string();
  if (!std::filesystem::is_regular_file(path, ec)) {
    std::string names;
    std::vector<std::string> found;
    for (const auto& e : std::filesystem::directory_iterator(manoeuvre_dir, ec))
      if (e.path().extension() == ".toml") found.push_back(e.path().stem().string());
    std::sort(found.begin(), found.end());
    for (const auto& f : found) names += (names.empty() ? "" : ", ") + f;
    return error("manoeuvre \"" + name_or_path + "\" is not in " + manoeuvre_dir + " (known: " + names + ")");
  }
  return path;
}

}  // namespace tunesim
