#include "sim_server/replay/desync.hpp"

#include <charconv>

namespace tunesim {

std::string DesyncReport::summary() const {
  std::string s = "DESYNC at tick " + std::to_string(first_diverging_tick) + " (snapshot tick " +
                  std::to_string(detected_at_tick) + " mismatched, tick " + std::to_string(last_matching_tick) +
                  " matched)";
  if (!components.empty()) {
    s += "; components:";
    for (const auto& c : components) s += " " + c;
  }
  if (!fields.empty()) {
    s += "; fields at tick " + std::to_string(fields_tick) + ":";
    const size_t shown = fields.size() < 8 ? fields.size() : 8;
    for (size_t i = 0; i < shown; ++i)
      s += " " + fields[i].component + "." + fields[i].field + " recorded " + fields[i].recorded + " replayed " +
           fields[i].replayed + (i + 1 < shown ? "," : "");
    if (fields.size() > shown) s += " (+" + std::to_string(fields.size() - shown) + " more)";
  }
  return s;
}

Result<void> validate_fault_injection(const FaultInjection& f, const SnapshotRegistry& registry) {
  if (f.tick < 1)
    return Error{"inject_desync.tick: 0 is not allowed, must be >= 1", "inject_desync.tick", "0", ">= 1"};
  const int c = registry.find(f.component);
  if (c < 0) {
    std::string names;
    for (size_t i = 0; i < registry.size(); ++i) names += (i ? ", " : "") + registry.at(i).name();
    return Error{"inject_desync.component: '" + f.component + "' is not a component; allowed: " + names,
                 "inject_desync.component", f.component, names};
  }
  const auto& fields = registry.at(c).field_names();
  for (const auto& n : fields)
    if (n == f.field) return {};
  std::string some;
  for (size_t i = 0; i < fields.size() && i < 12; ++i) some += (i ? ", " : "") + fields[i];
  if (fields.size() > 12) some += ", ...";
  return Error{"inject_desync.field: '" + f.field + "' is not a field of " + f.component + "; allowed: " + some,
               "inject_desync.field", f.field, some};
}

Result<FaultInjection> parse_fault_injection(std::string_view spec, const SnapshotRegistry& registry) {
  const auto colon = spec.find(':');
  const auto dot = spec.find('.', colon == std::string_view::npos ? 0 : colon);
  if (colon == std::string_view::npos || dot == std::string_view::npos)
    return Error{"inject_desync: '" + std::string(spec) + "' is not TICK:COMPONENT.FIELD", "inject_desync",
                 std::string(spec), "TICK:COMPONENT.FIELD"};
  FaultInjection f;
  const auto tick_text = spec.substr(0, colon);
  const auto [ptr, ec] = std::from_chars(tick_text.data(), tick_text.data() + tick_text.size(), f.tick);
  if (ec != std::errc() || ptr != tick_text.data() + tick_text.size() || tick_text.empty())
    return Error{"inject_desync.tick: '" + std::string(tick_text) + "' is not an integer in [1, 18446744073709551615]",
                 "inject_desync.tick", std::string(tick_text), "[1, 18446744073709551615]"};
  f.component = std::string(spec.substr(colon + 1, dot - colon - 1));
  f.field = std::string(spec.substr(dot + 1));
  if (auto v = validate_fault_injection(f, registry); !v) return v.error();
  return f;
}

}  // namespace tunesim
