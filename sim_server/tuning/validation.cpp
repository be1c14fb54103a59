#include "sim_server/tuning/validation.hpp"

#include <cmath>

#include "sim_server/tuning/parameter_table.hpp"

namespace tunesim {

Error make_error(const std::string& parameter, double value, const std::string& allowed,
                 const std::string& why) {
  Error e;
  e.field = parameter;
  e.value = format_number(value);
  e.range = allowed;
  e.message = parameter + " = " + e.value + " is not allowed: must be " + allowed;
  if (!why.empty()) e.message += " (" + why + ")";
  return e;
}

double rest_length_m(const DesignerParams& p) {
  return p.suspension.max_length_m / (1.0 - p.suspension.min_compression_ratio);
}

namespace {

void check_ranges(const DesignerParams& p, std::vector<Error>& errors) {
  for (const auto& info : parameter_table()) {
    const std::string unit = info.unit_suffix();
    if (info.kind == ParameterKind::kScalar) {
      const double v = info.get(p);
      if (!info.in_range(v)) errors.push_back(make_error(info.key(), v, "in " + info.range_text() + unit));
      continue;
    }
    const auto& values = info.get_array(p);
    const int count = static_cast<int>(values.size());
    if (count < info.min_count || count > info.max_count) {
      Error e;
      e.field = info.key();
      e.value = std::to_string(count) + " elements";
      e.range = std::to_string(info.min_count) + " to " + std::to_string(info.max_count) + " elements";
      e.message = info.key() + " has " + e.value + ": must have " + e.range;
      errors.push_back(e);
    }
    for (int i = 0; i < count; ++i) {
      if (!info.in_range(values[i])) {
        errors.push_back(make_error(info.key() + "[" + std::to_string(i) + "]", values[i],
                                    "in " + info.range_text() + unit));
      }
    }
  }
}

// How the travel and the grounded length set the spring, for messages about either.
constexpr const char* kSpringRateNote =
    "the spring rate follows: rest length = max_length_m / (1 - min_compression_ratio), "
    "elasticity = car_mass_kg g / (4 (rest length - grounded_length_m))";

void check_suspension(const DesignerParams& p, std::vector<Error>& errors) {
  const auto& s = p.suspension;
  if (!(s.min_length_m < s.max_length_m)) {
    errors.push_back(make_error("suspension.min_length_m", s.min_length_m,
                                "< suspension.max_length_m " + format_number(s.max_length_m) + " m",
                                "the travel is [min_length_m, max_length_m]: lower min_length_m or raise "
                                "max_length_m; moving max_length_m moves the rest length, and " +
                                    std::string(kSpringRateNote)));
    return;
  }
  if (!(s.grounded_length_m >= s.min_length_m && s.grounded_length_m <= s.max_length_m)) {
    const bool below = s.grounded_length_m < s.min_length_m;
    const std::string fix =
        below ? "lower suspension.min_length_m below " + format_number(s.grounded_length_m) +
                    " m or raise grounded_length_m (a longer grounded length stiffens the spring)"
              : "raise suspension.max_length_m above " + format_number(s.grounded_length_m) +
                    " m (it moves the rest length too) or lower grounded_length_m (a shorter grounded length "
                    "softens the spring)";
    errors.push_back(make_error("suspension.grounded_length_m", s.grounded_length_m,
                                "in [min_length_m " + format_number(s.min_length_m) + ", max_length_m " +
                                    format_number(s.max_length_m) + "] m",
                                "the idle car must sit inside the suspension travel: " + fix + "; " +
                                    kSpringRateNote));
    return;
  }
  const double rest = rest_length_m(p);
  if (s.min_compression_ratio >= 0 && s.min_compression_ratio < 1 && !(s.grounded_length_m < rest)) {
    errors.push_back(make_error("suspension.grounded_length_m", s.grounded_length_m,
                                "< rest length " + format_number(rest) + " m",
                                "rest length = max_length_m / (1 - min_compression_ratio); raise "
                                "min_compression_ratio or max_length_m, or lower grounded_length_m; the spring "
                                "rate car_mass_kg g / (4 (rest length - grounded_length_m)) follows"));
  }
}

void check_strictly_monotonic(const std::string& key, const std::vector<double>& v, bool increasing,
                              std::vector<Error>& errors) {
  for (size_t i = 1; i < v.size(); ++i) {
    const bool ok = increasing ? v[i] > v[i - 1] : v[i] < v[i - 1];
    if (!ok) {
      errors.push_back(make_error(key + "[" + std::to_string(i) + "]", v[i],
                                  std::string(increasing ? "> " : "< ") + key + "[" + std::to_string(i - 1) +
                                      "] " + format_number(v[i - 1]),
                                  increasing ? "values must be strictly increasing"
                                             : "values must be strictly decreasing"));
    }
  }
}

void check_drivetrain(const DesignerParams& p, std::vector<Error>& errors) {
  const auto& d = p.drivetrain;
  if (d.torque_curve_nm.size() != d.torque_curve_rpm.size()) {
    Error e;
    e.field = "drivetrain.torque_curve_nm";
    e.value = std::to_string(d.torque_curve_nm.size()) + " elements";
    e.range = std::to_string(d.torque_curve_rpm.size()) + " elements (one per torque_curve_rpm point)";
    e.message = e.field + " has " + e.value + ": must have " + e.range;
    errors.push_back(e);
  }
  check_strictly_monotonic("drivetrain.torque_curve_rpm", d.torque_curve_rpm, true, errors);
  check_strictly_monotonic("drivetrain.gear_ratios", d.gear_ratios, false, errors);
  if (!(d.shift_down_rpm > d.idle_rpm)) {
    errors.push_back(make_error("drivetrain.shift_down_rpm", d.shift_down_rpm,
                                "> idle_rpm " + format_number(d.idle_rpm) + " rpm"));
  }
  if (!(d.shift_up_rpm > d.shift_down_rpm)) {
    errors.push_back(make_error("drivetrain.shift_up_rpm", d.shift_up_rpm,
                                "> shift_down_rpm " + format_number(d.shift_down_rpm) + " rpm"));
  }
  if (!(d.redline_rpm >= d.shift_up_rpm)) {
    errors.push_back(make_error("drivetrain.redline_rpm", d.redline_rpm,
                                ">= shift_up_rpm " + format_number(d.shift_up_rpm) + " rpm"));
  }
  if (!d.torque_curve_rpm.empty() && !(d.redline_rpm <= d.torque_curve_rpm.back())) {
    errors.push_back(make_error("drivetrain.redline_rpm", d.redline_rpm,
                                "<= last torque_curve_rpm point " + format_number(d.torque_curve_rpm.back()) +
                                    " rpm",
                                "the torque curve must cover the engine's range"));
  }
  // After an up-shift the engine speed drops by r[n+1]/r[n]; it must stay above shift_down_rpm
  // or the automatic gearbox would shift straight back down.
  for (size_t i = 1; i < d.gear_ratios.size(); ++i) {
    if (!(d.gear_ratios[i - 1] > 0)) break;
    const double rpm_after_shift = d.shift_up_rpm * d.gear_ratios[i] / d.gear_ratios[i - 1];
    if (!(rpm_after_shift > d.shift_down_rpm)) {
      errors.push_back(make_error("drivetrain.shift_down_rpm", d.shift_down_rpm,
                                  "< " + format_number(rpm_after_shift) + " rpm (shift_up_rpm * gear_ratios[" +
                                      std::to_string(i) + "] / gear_ratios[" + std::to_string(i - 1) + "])",
                                  "the gearbox would shift down right after shifting up"));
      break;
    }
  }
}

}  // namespace

std::vector<Error> validate(const DesignerParams& params) {
  std::vector<Error> errors;
  check_ranges(params, errors);
  check_suspension(params, errors);
  check_drivetrain(params, errors);
  return errors;
}

std::vector<Error> validate_tick_dt(double dt_s) {
  std::vector<Error> errors;
  if (!(dt_s > 0 && dt_s <= kMaxTickDtS)) {
    errors.push_back(make_error("tick_dt_s", dt_s, "in (0, " + format_number(kMaxTickDtS) + "] s"));
  }
  return errors;
}

}  // namespace tunesim
