#pragma once
// Loads a track from a TOML file (format documented in data/tracks/README.md).
// The error names the file, the key, the value and the allowed range.
#include <string>

#include "sim_server/physics/track.hpp"
#include "sim_server/util/result.hpp"

namespace tunesim {

Result<Track> load_track_file(const std::string& path);
Result<Track> parse_track_toml(const std::string& text, const std::string& origin);

}  // namespace tunesim
