#pragma once
// Loads a track from a TOML file (format documented in data/tracks/README.md).
#include <string>
#include <variant>

#include "sim_server/physics/track.hpp"

namespace tunesim {

struct TrackFileError {
  std::string message;  // names the file, the key, the value and the allowed range
};

std::variant<Track, TrackFileError> load_track_file(const std::string& path);
std::variant<Track, TrackFileError> parse_track_toml(const std::string& text, const std::string& origin);

}  // namespace tunesim
