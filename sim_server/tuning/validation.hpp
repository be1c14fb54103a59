#pragma once
// Validation of designer parameters: every range in parameter_table() plus the constraints
// between parameters (grounded length inside the travel and below rest length, strictly
// increasing torque curve, ordered engine speeds ...). Errors name the parameter, the value
// and what is allowed: each is an Error (result.hpp) whose field is the parameter
// ("suspension.grounded_length_m", "drivetrain.gear_ratios[2]", "tick_dt_s"), value the offending
// value as text, range the allowed range or rule ("[0, 1)", "< rest length 0.5 m") and message
// one sentence: parameter = value, what is allowed.
#include <string>
#include <vector>

#include "sim_server/tuning/designer_params.hpp"
#include "sim_server/util/result.hpp"

namespace tunesim {

// All errors (empty when valid), in parameter table order, cross-parameter checks last.
std::vector<Error> validate(const DesignerParams& params);

// Tick dt accepted by solve(): (0, 0.05] s.
constexpr double kMaxTickDtS = 0.05;
std::vector<Error> validate_tick_dt(double dt_s);

// Rest length of the spring: max_length / (1 - min_compression_ratio) (m).
double rest_length_m(const DesignerParams& params);

// "name = value must be in RANGE (why)" as one message.
Error make_error(const std::string& parameter, double value, const std::string& allowed,
                 const std::string& why = "");

}  // namespace tunesim
