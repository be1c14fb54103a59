#pragma once
// A manoeuvre ready to run: the file (a name in manoeuvre_dir or a path) and the track it names.
#include <string>

#include "sim_server/physics/track.hpp"
#include "sim_server/study/manoeuvre.hpp"
#include "sim_server/util/result.hpp"

namespace tunesim {

struct ManoeuvreSetup {
  Manoeuvre manoeuvre;
  Track track;
};

// The error names the file, line, key, value and range (or the track file's error).
Result<ManoeuvreSetup> load_manoeuvre_setup(const std::string& name_or_path, const std::string& manoeuvre_dir);

}  // namespace tunesim
