#pragma once
// Renderings of a STATE message: a compact human-readable panel (for `watch`) and the decoded
// fields as JSON (via the embedded schema, so names match msgs/state_t.lcm).
#include <string>

#include <nlohmann/json.hpp>

#include "tunesim/state_t.hpp"

namespace tunesim::cli {

std::string state_panel(const tunesim::state_t& s);
nlohmann::ordered_json state_json(const tunesim::state_t& s);
// Looks up a dotted path such as "speed_m_per_s", "wheels[2].in_contact" or "position_m[0]"
// in a decoded message; numbers and booleans (as 0 / 1) only.
std::optional<double> json_path_number(const nlohmann::ordered_json& j, const std::string& path, std::string* error);

}  // namespace tunesim::cli
