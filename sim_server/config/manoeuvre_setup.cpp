#include "sim_server/config/manoeuvre_setup.hpp"

#include "sim_server/config/manoeuvre_file.hpp"
#include "sim_server/config/track_file.hpp"

namespace tunesim {

std::variant<ManoeuvreSetup, std::string> load_manoeuvre_setup(const std::string& name_or_path,
                                                                const std::string& manoeuvre_dir) {
  auto path = resolve_manoeuvre(name_or_path, manoeuvre_dir);
  if (auto* e = std::get_if<ManoeuvreFileError>(&path)) return e->message;
  auto m = load_manoeuvre_file(std::get<std::string>(path));
  if (auto* e = std::get_if<ManoeuvreFileError>(&m)) return e->message;
  Manoeuvre& man = std::get<Manoeuvre>(m);
  auto track = load_track_file(man.track_path);
  if (auto* e = std::get_if<TrackFileError>(&track)) return std::get<std::string>(path) + ": track = \"" + man.track + "\": " + e->message;
  return ManoeuvreSetup{std::move(man), std::move(std::get<Track>(track))};
}

}  // namespace tunesim
