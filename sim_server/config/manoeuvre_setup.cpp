#include "sim_server/config/manoeuvre_setup.hpp"

#include "sim_server/config/manoeuvre_file.hpp"
#include "sim_server/config/track_file.hpp"

namespace tunesim {

Result<ManoeuvreSetup> load_manoeuvre_setup(const std::string& name_or_path, const std::string& manoeuvre_dir) {
  auto path = resolve_manoeuvre(name_or_path, manoeuvre_dir);
  if (!path) return path.error();
  auto m = load_manoeuvre_file(*path);
  if (!m) return m.error();
  Manoeuvre& man = *m;
  auto track = load_track_file(man.track_path);
  if (auto* e = track.if_error()) return error(*path + ": track = \"" + man.track + "\": " + e->message);
  return ManoeuvreSetup{std::move(man), std::move(*track)};
}

}  // namespace tunesim
