#pragma once
// A compact human-readable panel of a STATE message (for `watch`); the fields by name as JSON
// come from the received bytes (output.hpp message_to_json, names as in msgs/state_t.lcm).
#include <string>

#include <nlohmann/json.hpp>

#include "sim_server/util/result.hpp"
#include "tunesim/state_t.hpp"

namespace tunesim::cli {

std::string state_panel(const tunesim::state_t& s);
// Looks up a dotted path such as "speed_m_per_s", "wheels[2].in_contact" or "position_m[0]"
// in a decoded message; numbers and booleans (as 0 / 1) only. The error names the path and the
// part of it that does not resolve.
Result<double> json_path_number(const nlohmann::ordered_json& j, const std::string& path);

}  // namespace tunesim::cli
