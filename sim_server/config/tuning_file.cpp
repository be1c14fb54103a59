#include "sim_server/config/tuning_file.hpp"

#include <fstream>
#include <sstream>
#include <utility>

#include <toml++/toml.h>

#include "sim_server/tuning/parameter_table.hpp"
#include "sim_server/tuning/validation.hpp"

namespace tunesim {
namespace {

std::string where(const std::string& origin, const toml::node& node) {
  const auto& src = node.source();
  if (src.begin.line == 0) return origin;
  return origin + ":" + std::to_string(src.begin.line);
}

std::string node_text(const toml::node& node) {
  std::ostringstream out;
  if (auto s = node.as_string()) {
    out << '"' << s->get() << '"';
  } else if (node.is_table()) {
    out << "a table";
  } else {
    node.visit([&](const auto& n) { out << n; });
  }
  return out.str();
}

// Empty when node is a number that a double holds exactly; else why not. toml++ answers
// value<double>() with nothing for an integer it cannot convert exactly (2^53 + 1): that must
// be an error naming the value, never a silent 0.
std::string read_number(const toml::node& node, double& value) {
  if (const auto* f = node.as_floating_point()) {
    value = f->get();
    return "";
  }
  const auto* i = node.as_integer();
  if (!i) return "is not a number";
  const int64_t iv = i->get();
  constexpr int64_t kExact = int64_t(1) << 53;
  const double d = static_cast<double>(iv);
  const bool exact = (iv >= -kExact && iv <= kExact) || (d < 9.223372036854775807e18 && static_cast<int64_t>(d) == iv);
  if (!exact)
    return "is an integer that a double cannot hold exactly (integers are exact up to 2^53 = 9007199254740992 in "
           "magnitude; write a float such as " + format_number(d) + " if that is meant)";
  value = d;
  return "";
}

void read_parameter(const ParameterInfo& info, const toml::node& node, const std::string& origin,
                    DesignerParams& out, std::vector<std::string>& problems) {
  const std::string unit = info.unit_suffix();
  if (info.kind == ParameterKind::kScalar) {
    double v = 0;
    if (auto why = read_number(node, v); !why.empty()) {
      problems.push_back(where(origin, node) + ": " + info.key() + " = " + node_text(node) + " " + why +
                         "; allowed " + info.range_text() + unit);
      return;
    }
    info.scalar(out) = v;
    return;
  }
  const toml::array* arr = node.as_array();
  if (!arr) {
    problems.push_back(where(origin, node) + ": " + info.key() + " = " + node_text(node) +
                       " is not an array of numbers; allowed " + std::to_string(info.min_count) + " to " +
                       std::to_string(info.max_count) + " numbers in " + info.range_text() + unit);
    return;
  }
  std::vector<double> values;
  for (size_t i = 0; i < arr->size(); ++i) {
    double v = 0;
    if (auto why = read_number(*arr->get(i), v); !why.empty()) {
      problems.push_back(where(origin, *arr->get(i)) + ": " + info.key() + "[" + std::to_string(i) +
                         "] = " + node_text(*arr->get(i)) + " " + why + "; allowed " + info.range_text() + unit);
      return;
    }
    values.push_back(v);
  }
  info.array(out) = values;
}

bool known_section(const std::string& name) {
  for (const auto& s : parameter_sections()) {
    if (s == name) return true;
  }
  return false;
}

std::string section_keys(const std::string& section) {
  std::string keys;
  for (const auto& info : parameter_table()) {
    if (info.section == section) append_item(keys, info.name);
  }
  return keys;
}

Error make_error(const std::vector<std::string>& problems) {
  std::string message;
  for (const auto& p : problems) append_item(message, p, "\n");
  return error(std::move(message));
}

}  // namespace

Result<DesignerParams> parse_tuning_toml(const std::string& text, const std::string& origin) {
  toml::table root;
#if TOML_EXCEPTIONS
  try {
    root = toml::parse(text, origin);
  } catch (const toml::parse_error& err) {
    return make_error({origin + ":" + std::to_string(err.source().begin.line) + ": TOML syntax error: " +
                       std::string(err.description())});
  }
#else
  toml::parse_result parsed = toml::parse(text, origin);
  if (!parsed) {
    return make_error({origin + ":" + std::to_string(parsed.error().source().begin.line) +
                       ": TOML syntax error: " + std::string(parsed.error().description())});
  }
  root = std::move(parsed).table();
#endif
  DesignerParams params = default_designer_params();
  std::vector<std::string> problems;
  for (const auto& [section_key, section_node] : root) {
    const std::string section(section_key.str());
    if (!known_section(section)) {
      problems.push_back(where(origin, section_node) + ": unknown section or key '" + section +
                         "'; allowed sections: body, suspension, tyre, drivetrain");
      continue;
    }
    const toml::table* table = section_node.as_table();
    if (!table) {
      problems.push_back(where(origin, section_node) + ": '" + section + "' must be a table [" + section + "]");
      continue;
    }
    for (const auto& [key, node] : *table) {
      const std::string full = section + "." + std::string(key.str());
      const ParameterInfo* info = find_parameter(full);
      if (!info) {
        problems.push_back(where(origin, node) + ": unknown key '" + full + "'; allowed keys in [" + section +
                           "]: " + section_keys(section));
        continue;
      }
      read_parameter(*info, node, origin, params, problems);
    }
  }
  if (problems.empty()) {
    for (const auto& e : validate(params)) {
      const std::string key = e.field.substr(0, e.field.find('['));
      const toml::node_view<const toml::node> node = std::as_const(root).at_path(key);
      problems.push_back((node ? where(origin, *node.node()) : origin) + ": " + e.message);
    }
  }
  if (!problems.empty()) return make_error(std::move(problems));
  return params;
}

Result<DesignerParams> load_tuning_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error({path + ": cannot open tuning file"});
  std::ostringstream text;
  text << in.rdbuf();
  return parse_tuning_toml(text.str(), path);
}

std::string tuning_to_toml(const DesignerParams& params) {
  std::ostringstream out;
  out << "# tunesim tuning: designer parameters (see tunesim-tune --help for the table).\n";
  for (const auto& section : parameter_sections()) {
    out << "\n[" << section << "]\n";
    for (const auto& info : parameter_table()) {
      if (info.section != section) continue;
      out << "# " << info.description << "; unit " << info.unit << ", range " << info.range_text();
      if (info.kind == ParameterKind::kArray) {
        out << ", " << info.min_count << " to " << info.max_count << " values\n";
        out << info.name << " = [";
        const auto& values = info.get_array(params);
        for (size_t i = 0; i < values.size(); ++i) out << (i ? ", " : "") << format_number(values[i]);
        out << "]\n";
      } else {
        out << ", default " << format_number(info.default_value) << "\n";
        out << info.name << " = " << format_number(info.get(params)) << "\n";
      }
    }
  }
  return out.str();
}

Result<void> save_tuning_file(const std::string& path, const DesignerParams& params) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return error(path + ": cannot write tuning file");
  out << tuning_to_toml(params);
  out.close();
  if (!out) return error(path + ": write failed");
  return {};
}

}  // namespace tunesim
