#include "sim_server/tuning/set_parameter.hpp"

#include <charconv>
#include <vector>

#include "sim_server/tuning/parameter_table.hpp"

namespace tunesim {
namespace {

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return "";
  const auto last = s.find_last_not_of(" \t\r\n");
  return s.substr(first, last - first + 1);
}

std::string known_keys() {
  std::string keys;
  for (const auto& info : parameter_table()) append_item(keys, info.key());
  return keys;
}

}  // namespace

bool parse_number(const std::string& text, double& value) {
  const std::string t = trim(text);
  if (t.empty()) return false;
  const char* begin = t.data();
  if (*begin == '+') ++begin;  // from_chars does not take a leading '+'
  auto res = std::from_chars(begin, t.data() + t.size(), value);
  return res.ec == std::errc() && res.ptr == t.data() + t.size();
}

Result<void> set_parameter(DesignerParams& params, const std::string& key, const std::string& value_text) {
  const ParameterInfo* info = find_parameter(trim(key));
  if (!info)
    return Error{"unknown tuning parameter '" + trim(key) + "'; known: " + known_keys(), trim(key), value_text,
                 known_keys()};
  const std::string unit = info->unit_suffix();
  const std::string range = info->range_text() + unit;
  if (info->kind == ParameterKind::kScalar) {
    double v = 0;
    if (!parse_number(value_text, v))
      return Error{info->key() + " = '" + trim(value_text) + "' is not a number; allowed " + range, info->key(),
                   trim(value_text), range};
    if (!info->in_range(v))
      return Error{info->key() + " = " + format_number(v) + " is not allowed: must be in " + range, info->key(),
                   format_number(v), range};
    info->scalar(params) = v;
    return {};
  }
  std::string t = trim(value_text);
  if (!t.empty() && t.front() == '[') t.erase(0, 1);
  if (!t.empty() && t.back() == ']') t.pop_back();
  std::vector<double> values;
  size_t start = 0;
  while (!trim(t).empty()) {
    const size_t comma = t.find(',', start);
    const std::string item = t.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    double v = 0;
    const std::string field = info->key() + "[" + std::to_string(values.size()) + "]";
    if (!parse_number(item, v))
      return Error{field + " = '" + trim(item) + "' is not a number; expected comma-separated numbers in " + range,
                   field, trim(item), range};
    if (!info->in_range(v))
      return Error{field + " = " + format_number(v) + " is not allowed: must be in " + range, field, format_number(v),
                   range};
    values.push_back(v);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  const int count = static_cast<int>(values.size());
  if (count < info->min_count || count > info->max_count) {
    const std::string counts = std::to_string(info->min_count) + " to " + std::to_string(info->max_count);
    return Error{info->key() + " has " + std::to_string(count) + " elements: must have " + counts, info->key(),
                 std::to_string(count) + " elements", counts + " elements"};
  }
  info->array(params) = values;
  return {};
}

Result<void> set_parameter_assignment(DesignerParams& params, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos)
    return Error{"expected key=value, got '" + assignment + "'", "assignment", assignment, "key=value"};
  return set_parameter(params, assignment.substr(0, eq), assignment.substr(eq + 1));
}

}  // namespace tunesim
