#pragma once
// What every offline tool starts with: a track file and a designer tuning file, the tuning
// solved at tick dt. The error names the file, key, value and range (or the first solver error).
#include <string>

#include "sim_server/physics/track.hpp"
#include "sim_server/tuning/solver.hpp"
#include "sim_server/util/result.hpp"

namespace tunesim {

struct SimSetup {
  Track track;
  SolveResult solved;
};

Result<SimSetup> load_sim_setup(const std::string& track_path, const std::string& tuning_path,
                                double dt_s = kDefaultTickDtS, bool force = false);

}  // namespace tunesim
