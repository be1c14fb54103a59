#include "sim_server/tuning/physics_validation.hpp"

#include <cmath>

#include "sim_server/tuning/parameter_table.hpp"

namespace tunesim {

namespace {

struct Checker {
  std::vector<Error>& errors;
  // lo < v <= hi when open_low, else lo <= v <= hi.
  void range(const std::string& name, double v, double lo, double hi, bool open_low, const char* unit) {
    if (!std::isfinite(v)) return;  // reported by the finiteness pass
    const bool ok = (open_low ? v > lo : v >= lo) && v <= hi;
    if (!ok)
      errors.push_back(make_error(name, v, std::string(open_low ? "in (" : "in [") + format_number(lo) + ", " +
                                               format_number(hi) + "]" + unit));
  }
  void positive(const std::string& name, double v, double hi, const char* unit) { range(name, v, 0, hi, true, unit); }
};

}  // namespace

std::vector<Error> validate_physics(const PhysicsParams& params, double dt_s) {
  std::vector<Error> errors;
  PhysicsParams p = params;
  for_each_field(p, [&](const std::string& name, auto& value) {
    if constexpr (std::is_floating_point_v<std::decay_t<decltype(value)>>)
      if (!std::isfinite(value)) errors.push_back(make_error(name, value, "finite"));
  });
  Checker c{errors};
  const auto& b = p.body;
  c.positive("body.car_mass_kg", b.car_mass_kg, 1e5, " kg");
  c.positive("body.wheel_mass_kg", b.wheel_mass_kg, 1e3, " kg");
  for (int i = 0; i < 3; ++i) {
    c.positive("body.half_extents_m." + std::string(1, "xyz"[i]), b.half_extents_m[i], 50, " m");
    c.positive("body.inertia_kg_m2." + std::string(1, "xyz"[i]), b.inertia_kg_m2[i], 1e9, " kg m^2");
  }
  for (int w = 0; w < kWheelCount; ++w)
    for (int i = 0; i < 3; ++i)
      c.range("body.mount_m[" + std::to_string(w) + "]." + std::string(1, "xyz"[i]), b.mount_m[w][i], -50, 50, false, " m");
  c.range("body.drag_coefficient_n_s2_per_m2", b.drag_coefficient_n_s2_per_m2, 0, 1e3, false, " N s^2/m^2");
  const auto& s = p.suspension;
  c.positive("suspension.rest_length_m", s.rest_length_m, 10, " m");
  c.positive("suspension.min_length_m", s.min_length_m, 10, " m");
  c.positive("suspension.max_length_m", s.max_length_m, 10, " m");
  if (std::isfinite(s.min_length_m) && std::isfinite(s.max_length_m) && !(s.min_length_m < s.max_length_m))
    errors.push_back(make_error("suspension.min_length_m", s.min_length_m,
                                "< suspension.max_length_m " + format_number(s.max_length_m) + " m"));
  else
    c.range("suspension.grounded_length_m", s.grounded_length_m, s.min_length_m, s.max_length_m, false, " m");
  c.range("suspension.elasticity_n_per_m", s.elasticity_n_per_m, 0, 1e9, false, " N/m");
  c.range("suspension.damper_n_s_per_m", s.damper_n_s_per_m, 0, 1e9, false, " N s/m");
  c.range("suspension.compressed_elasticity_n_per_m", s.compressed_elasticity_n_per_m, 0, 1e10, false, " N/m");
  c.range("suspension.compressed_damper_n_s_per_m", s.compressed_damper_n_s_per_m, 0, 1e9, false, " N s/m");
  const auto& t = p.tyre;
  c.positive("tyre.radius_m", t.radius_m, 5, " m");
  c.positive("tyre.contact_stiffness_n_per_m", t.contact_stiffness_n_per_m, 1e10, " N/m");
  c.range("tyre.contact_damper_n_s_per_m", t.contact_damper_n_s_per_m, 0, 1e9, false, " N s/m");
  c.range("tyre.friction_coefficient", t.friction_coefficient, 0, 10, false, "");
  c.positive("tyre.longitudinal_stiffness_n", t.longitudinal_stiffness_n, 1e9, " N");
  c.positive("tyre.cornering_stiffness_n_per_rad", t.cornering_stiffness_n_per_rad, 1e9, " N/rad");
  c.positive("tyre.low_speed_m_per_s", t.low_speed_m_per_s, 100, " m/s");
  c.positive("tyre.spin_inertia_kg_m2", t.spin_inertia_kg_m2, 1e6, " kg m^2");
  const auto& d = p.drivetrain;
  if (d.torque_point_count < 1 || d.torque_point_count > kMaxTorquePoints)
    errors.push_back(make_error("drivetrain.torque_point_count", d.torque_point_count,
                                "in [1, " + std::to_string(kMaxTorquePoints) + "]"));
  else
    for (int i = 0; i < d.torque_point_count; ++i) {
      c.range("drivetrain.torque_curve_rpm[" + std::to_string(i) + "]", d.torque_curve_rpm[i], 0, 1e5, false, " rpm");
      c.range("drivetrain.torque_curve_nm[" + std::to_string(i) + "]", d.torque_curve_nm[i], -1e5, 1e5, false, " N m");
    }
  if (d.gear_count < 1 || d.gear_count > kMaxGears)
    errors.push_back(make_error("drivetrain.gear_count", d.gear_count, "in [1, " + std::to_string(kMaxGears) + "]"));
  else
    for (int i = 0; i < d.gear_count; ++i)
      c.positive("drivetrain.gear_ratios[" + std::to_string(i) + "]", d.gear_ratios[i], 100, "");
  c.positive("drivetrain.reverse_ratio", d.reverse_ratio, 100, "");
  c.positive("drivetrain.final_drive_ratio", d.final_drive_ratio, 100, "");
  c.positive("drivetrain.idle_rpm", d.idle_rpm, 1e5, " rpm");
  c.positive("drivetrain.redline_rpm", d.redline_rpm, 1e5, " rpm");
  c.positive("drivetrain.shift_up_rpm", d.shift_up_rpm, 1e5, " rpm");
  c.positive("drivetrain.shift_down_rpm", d.shift_down_rpm, 1e5, " rpm");
  c.range("drivetrain.shift_delay_s", d.shift_delay_s, 0, 10, false, " s");
  c.range("drivetrain.brake_torque_front_nm", d.brake_torque_front_nm, 0, 1e6, false, " N m");
  c.range("drivetrain.brake_torque_rear_nm", d.brake_torque_rear_nm, 0, 1e6, false, " N m");
  c.range("drivetrain.handbrake_torque_nm", d.handbrake_torque_nm, 0, 1e6, false, " N m");
  c.range("drivetrain.max_steer_angle_rad", d.max_steer_angle_rad, 0, 1.5707963267948966, false, " rad");
  c.positive("drivetrain.drivetrain_efficiency", d.drivetrain_efficiency, 1, "");
  c.range("gravity_m_per_s2", p.gravity_m_per_s2, 0, 100, false, " m/s^2");
  if (std::isfinite(p.tick_dt_s) && p.tick_dt_s != dt_s)
    errors.push_back(make_error("tick_dt_s", p.tick_dt_s, format_number(dt_s) + " s, this daemon's step time (--dt)"));
  return errors;
}

}  // namespace tunesim
