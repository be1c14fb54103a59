#pragma once
// A tuning as the Python package takes it, turned into solved physics by the same code the
// daemon uses: a designer TOML file (load_tuning_file), then `key=value` assignments on top
// (set_parameter, as SET_TUNING's assignments), then the solver. Errors carry the daemon's
// text: each problem names the key, the value and the allowed range, joined by "; " (the
// Error's field, value and range are the first problem's).
#include <string>
#include <utility>
#include <vector>

#include "sim_server/tuning/designer_params.hpp"
#include "sim_server/tuning/solver.hpp"
#include "sim_server/util/result.hpp"

namespace tunesim::py {

struct TuningSpec {
  std::string file;                                     // empty: the built-in defaults
  std::vector<std::pair<std::string, std::string>> assignments;  // key, value text; applied in order
  double dt_s = kDefaultTickDtS;
  bool force = false;                                   // accept a tuning the stability report refuses
};

struct ResolvedTuning {
  DesignerParams designer;
  SolveResult solved;     // solved.ok
};

// The designer parameters: the file (or the defaults), then the assignments. The Error names the
// file (or "tuning"), key, value and range.
Result<DesignerParams> resolve_designer(const TuningSpec& spec);
// resolve_designer, then the solver at spec.dt_s; the Error as resolve_designer's, or the
// solver's problems.
Result<ResolvedTuning> resolve_tuning(const TuningSpec& spec);

}  // namespace tunesim::py
