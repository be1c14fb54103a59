#include "sim_server/config/sim_setup.hpp"

#include "sim_server/config/track_file.hpp"
#include "sim_server/config/tuning_file.hpp"

namespace tunesim {

std::variant<SimSetup, std::string> load_sim_setup(const std::string& track_path, const std::string& tuning_path,
                                                    double dt_s, bool force) {
  auto track_or = load_track_file(track_path);
  if (auto* e = std::get_if<TrackFileError>(&track_or)) return e->message;
  auto designer_or = load_tuning_file(tuning_path);
  if (auto* e = std::get_if<TuningFileError>(&designer_or)) return e->message;
  SolveResult solved = solve(std::get<DesignerParams>(designer_or), dt_s, force);
  if (!solved.ok) return solved.errors.empty() ? std::string("tuning refused") : solved.errors[0].message;
  return SimSetup{std::get<Track>(std::move(track_or)), std::move(solved)};
}

}  // namespace tunesim
