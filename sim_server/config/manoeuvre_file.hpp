#pragma once
// Loads a manoeuvre from a TOML file (format documented in data/manoeuvres/README.md). Errors
// name the file and line, the key, the value and the allowed range; unknown keys are errors.
#include <string>

#include "sim_server/study/manoeuvre.hpp"
#include "sim_server/util/result.hpp"

namespace tunesim {

Result<Manoeuvre> load_manoeuvre_file(const std::string& path);
// origin names the text in messages; base_dir resolves the track (base_dir/../tracks/NAME.toml
// for a name, base_dir/PATH for a path ending in .toml).
Result<Manoeuvre> parse_manoeuvre_toml(const std::string& text, const std::string& origin, const std::string& base_dir);
// A manoeuvre argument as a user gives it: an existing path, else NAME in manoeuvre_dir
// (NAME.toml). Names are 1..64 characters of [A-Za-z0-9_-]; error text otherwise.
Result<std::string> resolve_manoeuvre(const std::string& name_or_path, const std::string& manoeuvre_dir);
bool is_manoeuvre_name(const std::string& name);

}  // namespace tunesim
