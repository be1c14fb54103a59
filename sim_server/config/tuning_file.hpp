#pragma once
// Tuning files: designer parameters as TOML, one table per section ([body], [suspension],
// [tyre], [drivetrain]) with the keys of parameter_table(); missing keys take their defaults,
// unknown sections or keys are errors. Parsing validates (tuning/validation.hpp) too.
// The error's message holds all problems, one per line, each naming file, key, value and range.
#include <string>

#include "sim_server/tuning/designer_params.hpp"
#include "sim_server/util/result.hpp"

namespace tunesim {

Result<DesignerParams> load_tuning_file(const std::string& path);
// origin names the text in messages (a file path, "request", ...).
Result<DesignerParams> parse_tuning_toml(const std::string& text, const std::string& origin);

// Every parameter, commented with unit, range and description; parse_tuning_toml round-trips it.
std::string tuning_to_toml(const DesignerParams& params);
// Writes tuning_to_toml to path; the error names the path and what failed.
Result<void> save_tuning_file(const std::string& path, const DesignerParams& params);

}  // namespace tunesim
