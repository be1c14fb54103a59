#include "sim_server/tuning/parameter_table.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace tunesim {
namespace {

ParameterInfo scalar(const char* section, const char* name, const char* unit, double def, double lo,
                     double hi, const char* description, double& (*access)(DesignerParams&),
                     bool max_exclusive = false) {
  ParameterInfo info;  // strings move-assigned: assigning a const char* trips a GCC 12 -Wrestrict false positive
  info.section = std::string(section);
  info.name = std::string(name);
  info.unit = std::string(unit);
  info.kind = ParameterKind::kScalar;
  info.default_value = def;
  info.min_value = lo;
  info.max_value = hi;
  info.max_exclusive = max_exclusive;
  info.description = std::string(description);
  info.scalar = access;
  return info;
}

ParameterInfo array(const char* section, const char* name, const char* unit, std::vector<double> def,
                    double lo, double hi, int min_count, int max_count, const char* description,
                    std::vector<double>& (*access)(DesignerParams&)) {
  ParameterInfo info;  // strings move-assigned: assigning a const char* trips a GCC 12 -Wrestrict false positive
  info.section = std::string(section);
  info.name = std::string(name);
  info.unit = std::string(unit);
  info.kind = ParameterKind::kArray;
  info.default_values = std::move(def);
  info.min_value = lo;
  info.max_value = hi;
  info.min_count = min_count;
  info.max_count = max_count;
  info.description = std::string(description);
  info.array = access;
  return info;
}

#define TS_FIELD(sec, field) [](DesignerParams& p) -> double& { return p.sec.field; }
#define TS_ARRAY(sec, field) [](DesignerParams& p) -> std::vector<double>& { return p.sec.field; }

std::vector<ParameterInfo> build_table() {
  std::vector<ParameterInfo> t;
  // [body]
  t.push_back(scalar("body", "car_mass_kg", "kg", 1200, 300, 5000,
                     "sprung mass of the car, carried by the four springs", TS_FIELD(body, car_mass_kg)));
  t.push_back(scalar("body", "wheel_mass_kg", "kg", 10, 1, 60,
                     "mass of each wheel, moving along its suspension axis", TS_FIELD(body, wheel_mass_kg)));
  t.push_back(scalar("body", "wheelbase_m", "m", 2.6, 1.5, 4.5,
                     "distance between front and rear axles (mounts at x = +-wheelbase/2)",
                     TS_FIELD(body, wheelbase_m)));
  t.push_back(scalar("body", "track_width_m", "m", 1.6, 1.0, 2.5,
                     "distance between left and right wheels (mounts at y = +-track_width/2)",
                     TS_FIELD(body, track_width_m)));
  t.push_back(scalar("body", "body_length_m", "m", 4.2, 2.0, 7.0,
                     "length of the body box (collision and inertia)", TS_FIELD(body, body_length_m)));
  t.push_back(scalar("body", "body_width_m", "m", 1.8, 1.0, 3.0,
                     "width of the body box (collision and inertia)", TS_FIELD(body, body_width_m)));
  t.push_back(scalar("body", "body_height_m", "m", 0.7, 0.3, 3.0,
                     "height of the body box (collision and inertia)", TS_FIELD(body, body_height_m)));
  t.push_back(scalar("body", "mount_height_above_com_m", "m", 0.15, -0.5, 1.0,
                     "height of the suspension top mounts above the centre of mass",
                     TS_FIELD(body, mount_height_above_com_m)));
  t.push_back(scalar("body", "drag_coefficient_n_s2_per_m2", "N s^2/m^2", 0.4, 0, 5,
                     "aerodynamic drag k in F = -k |v| v", TS_FIELD(body, drag_coefficient_n_s2_per_m2)));
  // [suspension]
  t.push_back(scalar("suspension", "min_compression_ratio", "1", 0.2, 0, 1,
                     "rest length = max_length / (1 - ratio); 0 puts the rest length at max_length",
                     TS_FIELD(suspension, min_compression_ratio), /*max_exclusive=*/true));
  t.push_back(scalar("suspension", "max_length_m", "m", 0.40, 0.05, 2.0,
                     "longest suspension length; beyond it the compressed spring pulls back",
                     TS_FIELD(suspension, max_length_m)));
  t.push_back(scalar("suspension", "min_length_m", "m", 0.15, 0.01, 2.0,
                     "shortest suspension length (bump stop); below it the compressed spring pushes",
                     TS_FIELD(suspension, min_length_m)));
  t.push_back(scalar("suspension", "grounded_length_m", "m", 0.30, 0.01, 2.0,
                     "suspension length of the idle car; in [min_length_m, max_length_m], below rest length",
                     TS_FIELD(suspension, grounded_length_m)));
  t.push_back(scalar("suspension", "damping_factor", "1", 0.5, 0, 1,
                     "0 perfectly bouncy .. 1 absorbs the bounce: the damping ratio of the ride mode, the "
                     "quarter body M/4 on the suspension spring (damper = factor 2 sqrt(elasticity M/4))",
                     TS_FIELD(suspension, damping_factor)));
  t.push_back(scalar("suspension", "compressed_damping_factor", "1", 0.8, 0, 1,
                     "damping of the compressed spring outside [min_length_m, max_length_m]: compressed damper = "
                     "factor 2 sqrt(compressed elasticity M/4), a damping ratio of the quarter body M/4 on that "
                     "spring; for the wheel meeting the stop it is factor sqrt(M / (4 wheel_mass)) times critical "
                     "(0.8 gives 4.38 with the 1200 kg car, 10 kg wheels); outside the travel damper + compressed "
                     "damper is clamped to m_eff / dt, so above that sum's threshold the factor changes nothing",
                     TS_FIELD(suspension, compressed_damping_factor)));
  t.push_back(scalar("suspension", "max_penetration_m", "m", 0.05, 0.001, 0.5,
                     "how far a wheel hitting at max_collision_speed may pass the end of travel",
                     TS_FIELD(suspension, max_penetration_m)));
  t.push_back(scalar("suspension", "max_collision_speed_m_per_s", "m/s", 5, 0.1, 50,
                     "wheel speed along the suspension that max_penetration_m is designed for",
                     TS_FIELD(suspension, max_collision_speed_m_per_s)));
  // [tyre]
  t.push_back(scalar("tyre", "radius_m", "m", 0.35, 0.15, 0.8, "wheel radius", TS_FIELD(tyre, radius_m)));
  t.push_back(scalar("tyre", "contact_stiffness_n_per_m", "N/m", 200000, 1000, 1e7,
                     "penalty stiffness of the tyre against the ground", TS_FIELD(tyre, contact_stiffness_n_per_m)));
  t.push_back(scalar("tyre", "contact_damping_factor", "1", 0.3, 0, 1,
                     "contact damper = factor * 2 sqrt(contact_stiffness * wheel_mass)",
                     TS_FIELD(tyre, contact_damping_factor)));
  t.push_back(scalar("tyre", "friction_coefficient", "1", 1.1, 0.1, 3,
                     "radius of the friction circle relative to the normal load",
                     TS_FIELD(tyre, friction_coefficient)));
  t.push_back(scalar("tyre", "longitudinal_stiffness_n", "N", 60000, 1000, 1e6,
                     "dFx / d(slip ratio) at zero slip and the static wheel load (M/4 + m_w) g; "
                     "in proportion to the load up to 3 times it",
                     TS_FIELD(tyre, longitudinal_stiffness_n)));
  t.push_back(scalar("tyre", "cornering_stiffness_n_per_rad", "N/rad", 50000, 1000, 1e6,
                     "dFy / d(slip angle) at zero slip and the static wheel load (M/4 + m_w) g; "
                     "in proportion to the load up to 3 times it",
                     TS_FIELD(tyre, cornering_stiffness_n_per_rad)));
  t.push_back(scalar("tyre", "low_speed_m_per_s", "m/s", 2, 0.1, 10,
                     "slip denominators never go below this speed", TS_FIELD(tyre, low_speed_m_per_s)));
  // [drivetrain]
  t.push_back(array("drivetrain", "torque_curve_rpm", "rpm", {1000, 2000, 3000, 4000, 5000, 6000, 7000}, 500,
                    20000, 2, 12, "engine speeds of the torque curve, strictly increasing",
                    TS_ARRAY(drivetrain, torque_curve_rpm)));
  t.push_back(array("drivetrain", "torque_curve_nm", "N m", {200, 260, 300, 320, 310, 280, 230}, 0, 5000, 2, 12,
                    "engine torque at each torque_curve_rpm point", TS_ARRAY(drivetrain, torque_curve_nm)));
  t.push_back(array("drivetrain", "gear_ratios", "1", {3.5, 2.2, 1.5, 1.1, 0.9}, 0.3, 10, 1, 8,
                    "forward gear ratios, first gear first, strictly decreasing",
                    TS_ARRAY(drivetrain, gear_ratios)));
  t.push_back(scalar("drivetrain", "reverse_ratio", "1", 3.2, 0.3, 10, "reverse gear ratio",
                     TS_FIELD(drivetrain, reverse_ratio)));
  t.push_back(scalar("drivetrain", "final_drive_ratio", "1", 3.7, 1, 10, "differential ratio",
                     TS_FIELD(drivetrain, final_drive_ratio)));
  t.push_back(scalar("drivetrain", "idle_rpm", "rpm", 900, 300, 3000, "engine idle speed",
                     TS_FIELD(drivetrain, idle_rpm)));
  t.push_back(scalar("drivetrain", "redline_rpm", "rpm", 7000, 1000, 20000,
                     "highest engine speed; at most the last torque_curve_rpm point",
                     TS_FIELD(drivetrain, redline_rpm)));
  t.push_back(scalar("drivetrain", "shift_up_rpm", "rpm", 6300, 1000, 20000,
                     "automatic gearbox shifts up above this speed; below redline_rpm",
                     TS_FIELD(drivetrain, shift_up_rpm)));
  t.push_back(scalar("drivetrain", "shift_down_rpm", "rpm", 2600, 500, 20000,
                     "automatic gearbox shifts down below this speed; above idle_rpm",
                     TS_FIELD(drivetrain, shift_down_rpm)));
  t.push_back(scalar("drivetrain", "shift_delay_s", "s", 0.25, 0, 2,
                     "drive torque is cut for this long during a shift", TS_FIELD(drivetrain, shift_delay_s)));
  t.push_back(scalar("drivetrain", "brake_torque_front_nm", "N m", 2500, 0, 20000,
                     "full brake torque on each front wheel", TS_FIELD(drivetrain, brake_torque_front_nm)));
  t.push_back(scalar("drivetrain", "brake_torque_rear_nm", "N m", 1500, 0, 20000,
                     "full brake torque on each rear wheel", TS_FIELD(drivetrain, brake_torque_rear_nm)));
  t.push_back(scalar("drivetrain", "handbrake_torque_nm", "N m", 3000, 0, 20000,
                     "full handbrake torque on each rear wheel", TS_FIELD(drivetrain, handbrake_torque_nm)));
  t.push_back(scalar("drivetrain", "max_steer_angle_deg", "deg", 35, 1, 60,
                     "front wheel angle at full steer", TS_FIELD(drivetrain, max_steer_angle_deg)));
  t.push_back(scalar("drivetrain", "drivetrain_efficiency", "1", 0.9, 0.1, 1,
                     "fraction of engine torque that reaches the wheels", TS_FIELD(drivetrain, drivetrain_efficiency)));
  return t;
}

#undef TS_FIELD
#undef TS_ARRAY

}  // namespace

bool ParameterInfo::in_range(double v) const {
  if (!(v >= min_value)) return false;  // also rejects NaN
  return max_exclusive ? v < max_value : v <= max_value;
}

std::string ParameterInfo::range_text() const {
  std::string text(1, '[');
  text += format_number(min_value);
  text += ", ";
  text += format_number(max_value);
  text += max_exclusive ? ')' : ']';
  return text;
}

std::string ParameterInfo::unit_suffix() const {
  if (unit == "1") return "";
  std::string text(1, ' ');
  text += unit;
  return text;
}

void append_item(std::string& list, const std::string& item, const char* sep) {
  if (!list.empty()) list += sep;
  list += item;
}

const std::vector<ParameterInfo>& parameter_table() {
  static const std::vector<ParameterInfo> table = build_table();
  return table;
}

const ParameterInfo* find_parameter(const std::string& key) {
  for (const auto& info : parameter_table()) {
    if (info.key() == key) return &info;
  }
  return nullptr;
}

const std::vector<std::string>& parameter_sections() {
  static const std::vector<std::string> sections{"body", "suspension", "tyre", "drivetrain"};
  return sections;
}

std::string format_number(double v) {
  // Shortest round-trip text; plain decimals for everyday magnitudes, exponent form otherwise.
  char buf[400];
  const double a = std::fabs(v);
  // Integral values below 1e18 always in full: an integer in a message is never rounded.
  const bool plain = a == 0.0 || (a >= 1e-4 && a < 1e15) || (a < 1e18 && v == std::trunc(v));
  auto res = plain ? std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed)
                   : std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific);
  return std::string(buf, res.ptr);
}

std::string format_short(double v) {
  // Integral values exactly (2147483648, not 2.14748e+09); others to six digits.
  if (std::isfinite(v) && v == std::trunc(v) && std::fabs(v) < 1e15) return format_number(v);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

DesignerParams default_designer_params() {
  DesignerParams p;
  for (const auto& info : parameter_table()) {
    if (info.kind == ParameterKind::kScalar) {
      info.scalar(p) = info.default_value;
    } else {
      info.array(p) = info.default_values;
    }
  }
  return p;
}

}  // namespace tunesim
