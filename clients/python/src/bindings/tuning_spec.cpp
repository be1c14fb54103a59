#include "tuning_spec.hpp"

#include <variant>

#include "sim_server/config/tuning_file.hpp"
#include "sim_server/tuning/set_parameter.hpp"

namespace tunesim::py {

namespace {
// The problems joined by "; " behind origin; field, value and range are the first problem's.
class Problems {
 public:
  void add(const Error& e) {
    if (joined_.message.empty()) joined_ = e;
    else joined_.message += "; " + e.message;
  }
  bool any() const { return !joined_.message.empty(); }
  Error with_origin(const std::string& origin) const {
    Error e = joined_;
    e.message = origin + e.message;
    return e;
  }

 private:
  Error joined_;
};

// The file loader's messages name the file already; the rest are prefixed with their origin.
std::string origin_of(const TuningSpec& spec) { return (spec.file.empty() ? std::string("tuning") : spec.file) + ": "; }
}  // namespace

Result<DesignerParams> resolve_designer(const TuningSpec& spec) {
  DesignerParams designer = default_designer_params();
  if (!spec.file.empty()) {
    auto r = load_tuning_file(spec.file);
    if (auto* e = r.if_error()) return *e;
    designer = *r;
  }
  Problems problems;
  for (const auto& [key, value] : spec.assignments)
    if (auto set = set_parameter(designer, key, value); auto* e = set.if_error())
      problems.add(*e);
  if (problems.any()) return problems.with_origin(origin_of(spec));
  return designer;
}

Result<ResolvedTuning> resolve_tuning(const TuningSpec& spec) {
  auto designer = resolve_designer(spec);
  if (auto* e = designer.if_error()) return *e;
  ResolvedTuning out;
  out.designer = std::move(*designer);
  Problems problems;
  if (const auto dt_errors = validate_tick_dt(spec.dt_s); !dt_errors.empty()) {
    for (const auto& e : dt_errors) problems.add(e);
  } else {
    out.solved = solve(out.designer, spec.dt_s, spec.force);
    if (!out.solved.ok) {
      for (const auto& e : out.solved.errors) problems.add(e);
      if (!problems.any()) problems.add(error("tuning rejected by the solver"));
    }
  }
  if (problems.any()) return problems.with_origin(origin_of(spec));
  return out;
}

}  // namespace tunesim::py
