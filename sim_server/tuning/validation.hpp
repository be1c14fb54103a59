#pragma once
// Validation of designer parameters: every range in parameter_table() plus the constraints
// between parameters (grounded length inside the travel and below rest length, strictly
// increasing torque curve, ordered engine speeds ...). Errors name the parameter, the value
// and what is allowed.
#include <string>
#include <vector>

#include "sim_server/tuning/designer_params.hpp"

namespace tunesim {

struct ValidationError {
  std::string parameter;  // "suspension.grounded_length_m", "drivetrain.gear_ratios[2]", "tick_dt_s"
  std::string value;      // the offending value as text
  std::string allowed;    // the allowed range or rule, e.g. "[0, 1)" or "< rest length 0.5 m"
  std::string message;    // one sentence: parameter = value, what is allowed
};

// All errors (empty when valid), in parameter table order, cross-parameter checks last.
std::vector<ValidationError> validate(const DesignerParams& params);

// Tick dt accepted by solve(): (0, 0.05] s.
constexpr double kMaxTickDtS = 0.05;
std::vector<ValidationError> validate_tick_dt(double dt_s);

// Rest length of the spring: max_length / (1 - min_compression_ratio) (m).
double rest_length_m(const DesignerParams& params);

// "name = value must be in RANGE (why)" as one message.
ValidationError make_error(const std::string& parameter, double value, const std::string& allowed,
                           const std::string& why = "");

}  // namespace tunesim
