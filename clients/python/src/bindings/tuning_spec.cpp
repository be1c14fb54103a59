#include "tuning_spec.hpp"

#include <variant>

#include "sim_server/config/tuning_file.hpp"
#include "sim_server/tuning/set_parameter.hpp"

namespace tunesim::py {

namespace {
void append(std::string& joined, const std::string& line) {
  if (!joined.empty()) joined += "; ";
  joined += line;
}
}  // namespace

ResolvedTuning resolve_tuning(const TuningSpec& spec) {
  ResolvedTuning out;
  out.designer = default_designer_params();
  if (!spec.file.empty()) {
    auto r = load_tuning_file(spec.file);
    if (auto* e = r.if_error()) {
      out.error = e->message;
      return out;
    }
    out.designer = *r;
  }
  // The file loader's messages name the file already; the rest are prefixed with their origin.
  const std::string origin = (spec.file.empty() ? std::string("tuning") : spec.file) + ": ";
  for (const auto& [key, value] : spec.assignments)
    if (auto set = set_parameter(out.designer, key, value); !set) append(out.error, set.error().message);
  if (out.error.empty()) {
    if (const auto dt_errors = validate_tick_dt(spec.dt_s); !dt_errors.empty()) {
      for (const auto& e : dt_errors) append(out.error, e.message);
    } else {
      out.solved = solve(out.designer, spec.dt_s, spec.force);
      if (!out.solved.ok) {
        for (const auto& e : out.solved.errors) append(out.error, e.message);
        if (out.error.empty()) out.error = "tuning rejected by the solver";
      }
    }
  }
  if (!out.error.empty()) out.error = origin + out.error;
  return out;
}

}  // namespace tunesim::py
