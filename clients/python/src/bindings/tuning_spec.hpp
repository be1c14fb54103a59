#pragma once
// A tuning as the Python package takes it, turned into solved physics by the same code the
// daemon uses: a designer TOML file (load_tuning_file), then `key=value` assignments on top
// (set_parameter, as SET_TUNING's assignments), then the solver. Errors carry the daemon's
// text: each problem names the key, the value and the allowed range, joined by "; ".
#include <string>
#include <utility>
#include <vector>

#include "sim_server/tuning/designer_params.hpp"
#include "sim_server/tuning/solver.hpp"

namespace tunesim::py {

struct TuningSpec {
  std::string file;                                     // empty: the built-in defaults
  std::vector<std::pair<std::string, std::string>> assignments;  // key, value text; applied in order
  double dt_s = kDefaultTickDtS;
  bool force = false;                                   // accept a tuning the stability report refuses
};

struct ResolvedTuning {
  std::string error;      // empty on success; names the file (or "tuning"), key, value and range
  DesignerParams designer;
  SolveResult solved;     // ok when error is empty
};

ResolvedTuning resolve_tuning(const TuningSpec& spec);

}  // namespace tunesim::py
