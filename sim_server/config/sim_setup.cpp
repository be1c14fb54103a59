#include "sim_server/config/sim_setup.hpp"

#include "sim_server/config/track_file.hpp"
#include "sim_server/config/tuning_file.hpp"

namespace tunesim {

Result<SimSetup> load_sim_setup(const std::string& track_path, const std::string& tuning_path, double dt_s, bool force) {
  auto track_or = load_track_file(track_path);
  if (!track_or) return track_or.error();
  auto designer_or = load_tuning_file(tuning_path);
  if (!designer_or) return designer_or.error();
  SolveResult solved = solve(*designer_or, dt_s, force);
  if (!solved.ok) return error(solved.errors.empty() ? std::string("tuning refused") : solved.errors[0].message);
  return SimSetup{std::move(*track_or), std::move(solved)};
}

}  // namespace tunesim
