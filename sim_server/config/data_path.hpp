#pragma once
// Where a program finds its default data (data/tracks, data/tunings, data/manoeuvres) wherever it
// is started: the first of
//   1. <directory of the executable>/data                  (a program copied next to its data)
//   2. <directory of the executable>/../share/tunesim/data  (installed: cmake --install)
//   3. the data/ of the source tree the program was built from  (build/bin/... in a checkout)
// that holds the file. Paths the user gives on a command line stay relative to the working
// directory; only the defaults are looked up here.
#include <string>
#include <vector>

namespace tunesim {

// Candidate data directories, in lookup order (existing or not).
std::vector<std::string> data_dirs();
// The first existing <dir>/<relative> (e.g. "tracks/gym.toml"); if none exists, the source-tree
// path, so that the error of the caller names a full path.
std::string default_data_path(const std::string& relative);

}  // namespace tunesim
