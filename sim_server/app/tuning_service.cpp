#include "sim_server/app/tuning_service.hpp"

#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sim_server/config/tuning_file.hpp"
#include "sim_server/tuning/set_parameter.hpp"
#include "sim_server/tuning/solver.hpp"

namespace tunesim::app {

namespace {
std::string join(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) {
    if (!s.empty()) s += "; ";
    s += l;
  }
  return s;
}

// The solver's errors as one Error: every message joined; field, value and range when there
// is exactly one problem to name.
Error solver_error(const std::vector<Error>& errors, const std::string& prefix) {
  std::vector<std::string> msgs;
  for (const auto& e : errors) msgs.push_back(e.message);
  Error e = error(prefix + join(msgs));
  if (errors.size() == 1) {
    e.field = errors.front().field;
    e.value = errors.front().value;
    e.range = errors.front().range;
  }
  return e;
}
}  // namespace

std::string physics_params_json(const PhysicsParams& params, const std::vector<std::string>& binding_limits, bool forced) {
  nlohmann::ordered_json j;
  nlohmann::ordered_json physics = nlohmann::ordered_json::object();
  PhysicsParams p = params;
  for_each_field(p, [&](const std::string& name, auto& value) { physics[name] = value; });
  j["physics"] = physics;
  j["binding_limits"] = binding_limits;
  j["forced"] = forced;
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

Result<void> TuningService::load_initial(const std::string& path, bool path_given, double dt_s) {
  dt_s_ = dt_s;
  DesignerParams designer = default_designer_params();
  std::string source = "built-in defaults";
  std::ifstream probe(path);
  if (probe.good()) {
    auto r = load_tuning_file(path);
    if (auto* e = r.if_error()) return *e;
    designer = *r;
    source = path;
  } else if (path_given) {
    return Error{"tuning = '" + path + "': cannot open the file", "tuning", path, "a readable tuning file"};
  }
  const SolveResult solved = solve(designer, dt_s_, false);
  if (!solved.ok) return solver_error(solved.errors, source + ": ");
  std::lock_guard<std::mutex> lock(mutex_);
  designer_ = designer;
  physics_ = solved.physics;
  derived_json_ = physics_params_json(solved.physics, solved.binding_limits, solved.forced);
  warnings_ = solved.binding_limits;
  source_ = source;
  revision_ = applied_revision_ = 0;
  return {};
}

Result<TuningChange> TuningService::accept(DesignerParams designer, const std::string& source) {
  TuningChange change;
  const SolveResult solved = solve(designer, dt_s_, false);
  if (!solved.ok) {
    if (solved.errors.empty()) return error("tuning rejected by the solver");
    return solver_error(solved.errors, "");
  }
  change.designer = designer;
  change.physics = solved.physics;
  change.warnings = solved.binding_limits;
  std::lock_guard<std::mutex> lock(mutex_);
  designer_ = designer;
  physics_ = solved.physics;
  derived_json_ = physics_params_json(solved.physics, solved.binding_limits, solved.forced);
  warnings_ = solved.binding_limits;
  source_ = source;
  designer_in_force_ = true;
  change.revision = ++revision_;
  return change;
}

Result<TuningChange> TuningService::accept_toml(const std::string& text, const std::string& source) {
  auto r = parse_tuning_toml(text, "request_t.text");
  if (auto* e = r.if_error()) return *e;
  return accept(*r, source);
}

Result<TuningChange> TuningService::accept_assignments(const std::string& text, const std::string& source) {
  DesignerParams designer;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    designer = designer_;
  }
  std::string normalized = text;
  for (char& c : normalized)
    if (c == ';' || c == '\n' || c == '\r' || c == '\t') c = ' ';
  std::istringstream in(normalized);
  std::string assignment;
  std::vector<std::string> errors;
  int count = 0;
  while (in >> assignment) {
    ++count;
    if (auto set = set_parameter_assignment(designer, assignment); !set) errors.push_back(set.error().message);
  }
  if (count == 0) errors.push_back("request_t.text has no key=value pair");
  if (!errors.empty()) return error(join(errors));
  return accept(designer, source);
}

void TuningService::mark_applied(int64_t revision, int64_t tick) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (revision > applied_revision_) {
    applied_revision_ = revision;
    applied_tick_ = tick;
  }
}

namespace {
// Field by field, bit for bit (a NaN field never compares equal to itself with ==).
bool same_physics(const PhysicsParams& a, const PhysicsParams& b) {
  std::vector<double> va, vb;
  PhysicsParams x = a, y = b;
  for_each_field(x, [&](const std::string&, auto& v) { va.push_back(static_cast<double>(v)); });
  for_each_field(y, [&](const std::string&, auto& v) { vb.push_back(static_cast<double>(v)); });
  return va.size() == vb.size() && std::memcmp(va.data(), vb.data(), va.size() * sizeof(double)) == 0;
}
}  // namespace

bool TuningService::adopt_physics(const PhysicsParams& physics, const std::string& source, int64_t tick) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (same_physics(physics, physics_)) return false;
  physics_ = physics;
  derived_json_ = physics_params_json(physics, {}, false);
  warnings_.clear();
  source_ = source;
  designer_in_force_ = false;
  revision_ = applied_revision_ = revision_ + 1;
  applied_tick_ = tick;
  return true;
}

PhysicsParams TuningService::initial_physics() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return physics_;
}
int64_t TuningService::revision() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return revision_;
}
int64_t TuningService::applied_revision() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return applied_revision_;
}

tunesim::tuning_t TuningService::message() const {
  std::lock_guard<std::mutex> lock(mutex_);
  tunesim::tuning_t t;
  t.revision = revision_;
  t.applied_tick = applied_tick_;
  t.source = source_;
  t.designer_toml = tuning_to_toml(designer_);
  if (!designer_in_force_)
    t.designer_toml = "# The physics in force came from " + source_ +
                      "; the designer parameters below are the last accepted ones and do not derive it.\n" +
                      t.designer_toml;
  t.derived_json = derived_json_;
  return t;
}

std::string TuningService::get_json() const {
  const tunesim::tuning_t t = message();
  nlohmann::ordered_json j;
  j["revision"] = t.revision;
  j["applied_tick"] = t.applied_tick;
  j["source"] = t.source;
  j["designer_toml"] = t.designer_toml;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    j["designer_in_force"] = designer_in_force_;
  }
  j["derived"] = nlohmann::json::parse(t.derived_json, nullptr, false);
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace tunesim::app
