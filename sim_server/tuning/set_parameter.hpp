#pragma once
// Sets one designer parameter from text, as `tune set suspension.damping_factor=0.7` sends it.
// Scalars take a number ("0.7", "2e5"); arrays take comma-separated numbers, brackets optional
// ("[3.5, 2.2, 1.5]"). The value must be in the parameter's own range; constraints between
// parameters are checked later by validate().
#include <string>

#include "sim_server/tuning/designer_params.hpp"
#include "sim_server/util/result.hpp"

namespace tunesim {

// On error (naming key, value, allowed range; also as the Error's parts) params are unchanged.
Result<void> set_parameter(DesignerParams& params, const std::string& key, const std::string& value_text);

// Parses "key=value" and calls set_parameter.
Result<void> set_parameter_assignment(DesignerParams& params, const std::string& assignment);

// Parses a whole string as one finite-or-not double (no trailing characters). False on failure.
bool parse_number(const std::string& text, double& value);

}  // namespace tunesim
