#pragma once
// The one table of designer parameters: key, unit, default, valid range, description.
// Validation, set_parameter, the TOML reader/writer, JSON output and --help all read it.
#include <string>
#include <vector>

#include "sim_server/tuning/designer_params.hpp"

namespace tunesim {

enum class ParameterKind { kScalar, kArray };

struct ParameterInfo {
  std::string section;      // TOML table: body, suspension, tyre, drivetrain
  std::string name;         // key inside the section, unit in the name
  std::string unit;         // "kg", "m", "1" for dimensionless ...
  ParameterKind kind = ParameterKind::kScalar;
  double default_value = 0;                 // scalars
  std::vector<double> default_values;       // arrays
  double min_value = 0;                     // range of the value (of each element for arrays)
  double max_value = 0;
  bool max_exclusive = false;               // range is [min, max) instead of [min, max]
  int min_count = 0;                        // arrays: allowed element count
  int max_count = 0;
  std::string description;
  double& (*scalar)(DesignerParams&) = nullptr;
  std::vector<double>& (*array)(DesignerParams&) = nullptr;

  std::string key() const { return section + "." + name; }  // "suspension.damping_factor"
  bool in_range(double v) const;            // false for NaN
  std::string range_text() const;           // "[0, 1)" or "[0, 1]"
  std::string unit_suffix() const;          // " kg", or "" when dimensionless
  double get(const DesignerParams& p) const { return scalar(const_cast<DesignerParams&>(p)); }
  const std::vector<double>& get_array(const DesignerParams& p) const {
    return array(const_cast<DesignerParams&>(p));
  }
};

// All parameters in file order (sections body, suspension, tyre, drivetrain).
const std::vector<ParameterInfo>& parameter_table();
// Entry for "section.name", or nullptr.
const ParameterInfo* find_parameter(const std::string& key);
// The section names in file order.
const std::vector<std::string>& parameter_sections();

// Appends item to list, separated by sep when list is not empty.
void append_item(std::string& list, const std::string& item, const char* sep = ", ");

// Shortest text that parses back to the same double ("0.3", "200000", "1e-05").
std::string format_number(double v);
// Six significant digits for messages ("9677.42").
std::string format_short(double v);

}  // namespace tunesim
