#include "sim_server/tuning/solver.hpp"

#include <cmath>

#include "sim_server/tuning/clearance.hpp"
#include "sim_server/tuning/parameter_table.hpp"
#include "sim_server/tuning/tread_stability.hpp"

namespace tunesim {
namespace {

DerivedQuantities derive(const DesignerParams& d) {
  const auto& b = d.body;
  const auto& s = d.suspension;
  DerivedQuantities q;
  q.rest_length_m = rest_length_m(d);
  q.static_compression_m = q.rest_length_m - s.grounded_length_m;
  q.quarter_mass_kg = b.car_mass_kg / 4.0;
  q.static_load_per_wheel_n = b.car_mass_kg * kGravityMPerS2 / 4.0;
  q.suspension_reduced_mass_kg = reduced_mass_kg(q.quarter_mass_kg, b.wheel_mass_kg);
  q.elasticity_n_per_m = b.car_mass_kg * kGravityMPerS2 / (4.0 * q.static_compression_m);
  q.compressed_elasticity_n_per_m = b.wheel_mass_kg * s.max_collision_speed_m_per_s * s.max_collision_speed_m_per_s /
                                    (s.max_penetration_m * s.max_penetration_m);
  q.requested_damper_n_s_per_m = s.damping_factor * 2.0 * std::sqrt(q.elasticity_n_per_m * b.car_mass_kg / 4.0);
  q.requested_compressed_damper_n_s_per_m =
      s.compressed_damping_factor * 2.0 * std::sqrt(q.compressed_elasticity_n_per_m * b.car_mass_kg / 4.0);
  q.requested_contact_damper_n_s_per_m =
      d.tyre.contact_damping_factor * 2.0 * std::sqrt(d.tyre.contact_stiffness_n_per_m * b.wheel_mass_kg);
  q.spin_inertia_kg_m2 = 0.5 * b.wheel_mass_kg * d.tyre.radius_m * d.tyre.radius_m;
  return q;
}

void fill_body(const DesignerParams& d, BodyParams& out) {
  const auto& b = d.body;
  out.car_mass_kg = b.car_mass_kg;
  out.wheel_mass_kg = b.wheel_mass_kg;
  out.half_extents_m = Vec3(b.body_length_m / 2.0, b.body_width_m / 2.0, b.body_height_m / 2.0);
  // Solid box about its centre: I_xx = m/12 (w^2 + h^2), I_yy = m/12 (l^2 + h^2), I_zz = m/12 (l^2 + w^2).
  const double l2 = b.body_length_m * b.body_length_m;
  const double w2 = b.body_width_m * b.body_width_m;
  const double h2 = b.body_height_m * b.body_height_m;
  out.inertia_kg_m2 = Vec3(b.car_mass_kg / 12.0 * (w2 + h2), b.car_mass_kg / 12.0 * (l2 + h2),
                           b.car_mass_kg / 12.0 * (l2 + w2));
  const double x = b.wheelbase_m / 2.0, y = b.track_width_m / 2.0, z = b.mount_height_above_com_m;
  out.mount_m[0] = Vec3(x, y, z);    // front-left
  out.mount_m[1] = Vec3(x, -y, z);   // front-right
  out.mount_m[2] = Vec3(-x, y, z);   // rear-left
  out.mount_m[3] = Vec3(-x, -y, z);  // rear-right
  out.drag_coefficient_n_s2_per_m2 = b.drag_coefficient_n_s2_per_m2;
}

void fill_drivetrain(const DrivetrainDesign& d, DrivetrainParams& out) {
  out.torque_curve_rpm.fill(0.0);
  out.torque_curve_nm.fill(0.0);
  out.gear_ratios.fill(0.0);
  out.torque_point_count = static_cast<int32_t>(d.torque_curve_rpm.size());
  for (size_t i = 0; i < d.torque_curve_rpm.size(); ++i) {
    out.torque_curve_rpm[i] = d.torque_curve_rpm[i];
    out.torque_curve_nm[i] = d.torque_curve_nm[i];
  }
  out.gear_count = static_cast<int32_t>(d.gear_ratios.size());
  for (size_t i = 0; i < d.gear_ratios.size(); ++i) out.gear_ratios[i] = d.gear_ratios[i];
  out.reverse_ratio = d.reverse_ratio;
  out.final_drive_ratio = d.final_drive_ratio;
  out.idle_rpm = d.idle_rpm;
  out.redline_rpm = d.redline_rpm;
  out.shift_up_rpm = d.shift_up_rpm;
  out.shift_down_rpm = d.shift_down_rpm;
  out.shift_delay_s = d.shift_delay_s;
  out.brake_torque_front_nm = d.brake_torque_front_nm;
  out.brake_torque_rear_nm = d.brake_torque_rear_nm;
  out.handbrake_torque_nm = d.handbrake_torque_nm;
  out.max_steer_angle_rad = d.max_steer_angle_deg * kPi / 180.0;
  out.drivetrain_efficiency = d.drivetrain_efficiency;
}

QuarterCar quarter_car(const DesignerParams& d, const DerivedQuantities& q, double spring, double damper,
                       double contact_damper) {
  QuarterCar c;
  c.sprung_mass_kg = q.quarter_mass_kg;
  c.wheel_mass_kg = d.body.wheel_mass_kg;
  c.spring_n_per_m = spring;
  c.damper_n_s_per_m = damper;
  c.tyre_stiffness_n_per_m = d.tyre.contact_stiffness_n_per_m;
  c.tyre_damper_n_s_per_m = contact_damper;
  return c;
}

// Normal regime: spring k, damper c. Compressed regime (outside [min_length, max_length]) as the
// physics integrates it: both pairs act, k + kc and c + cc, the sum clamped at run time.
ParameterSetStability analyse_set(const DesignerParams& d, const DerivedQuantities& q, double damper,
                                  double outside_travel_damper, double contact_damper, double dt_s) {
  ParameterSetStability s;
  s.normal = analyse_regime("normal", quarter_car(d, q, q.elasticity_n_per_m, damper, contact_damper), dt_s);
  s.compressed = analyse_regime("compressed",
                                quarter_car(d, q, q.elasticity_n_per_m + q.compressed_elasticity_n_per_m,
                                            outside_travel_damper, contact_damper),
                                dt_s);
  s.stable = s.normal.stable && s.compressed.stable;
  return s;
}

// The error for one mode outside the RK4 region: message "NAME mode unstable under RK4: lambda*dt
// = z, |R(z)| = a > 1" (the binding-limit line; callers append what to change).
Error unstable_mode(const std::string& parameter, const std::string& name, const ModeReport& m, double dt_s) {
  const std::string z = format_short(m.z_re) + (m.z_im >= 0 ? "+" : "") + format_short(m.z_im) + "i";
  Error e;
  e.field = parameter;
  e.value = "lambda*dt = " + z;
  e.range = "|1 + z + z^2/2 + z^3/6 + z^4/24| <= 1 at tick_dt_s " + format_short(dt_s);
  e.message = name + " mode unstable under RK4: lambda*dt = " + z + ", |R(z)| = " + format_short(m.rk4_amplification) +
              " > 1";
  return e;
}

void note_instability(const std::string& set, const RegimeReport& r, double dt_s, std::vector<std::string>& limits,
                      std::vector<Error>* errors) {
  for (const auto& m : r.modes) {
    if (m.stable) continue;
    Error e =
        unstable_mode("stability." + set + "." + r.regime + "." + m.label, set + " " + r.regime + " " + m.label, m, dt_s);
    limits.push_back(e.message);
    if (errors) {
      e.message += std::string("; soften the ") +
                   (r.regime == "compressed" ? "compressed spring (raise suspension.max_penetration_m)"
                                             : "spring or dampers") +
                   " or lower tick_dt_s";
      errors->push_back(e);
    }
  }
  for (size_t i = 0; i < r.undamped_modes.size(); ++i) {
    const auto& u = r.undamped_modes[i];
    if (!u.passes) {
      limits.push_back(set + " " + r.regime + " undamped mode " + std::to_string(i) + " exceeds the naive bound: " +
                       "dt 2 pi / period = " + format_short(u.omega_dt) + " >= 2.828");
    }
  }
}

// Returns whether every tread mode is stable; each unstable one becomes a binding limit and an error.
bool note_tread_instability(const std::vector<TreadModeReport>& modes, double dt_s, std::vector<std::string>& limits,
                            std::vector<Error>& errors) {
  bool stable = true;
  for (const auto& t : modes) {
    for (const auto& m : t.modes) {
      if (m.stable) continue;
      stable = false;
      Error e = unstable_mode("stability." + t.name, t.name, m, dt_s);
      limits.push_back(e.message);
      const bool lateral = t.name.rfind("tread_lateral", 0) == 0;
      e.message += std::string(lateral ? "; lower tyre.cornering_stiffness_n_per_rad or raise body.car_mass_kg"
                                       : "; lower tyre.longitudinal_stiffness_n, or raise the spin inertia 0.5 m_w "
                                         "r^2 (body.wheel_mass_kg, tyre.radius_m)") +
                   ", or lower tick_dt_s";
      errors.push_back(e);
    }
  }
  return stable;
}

}  // namespace

SolveResult solve(const DesignerParams& designer, double dt_s, bool force) {
  SolveResult result;
  result.errors = validate_tick_dt(dt_s);
  auto designer_errors = validate(designer);
  result.errors.insert(result.errors.end(), designer_errors.begin(), designer_errors.end());
  if (!result.errors.empty()) return result;

  const DerivedQuantities q = derive(designer);
  result.derived = q;
  const DamperClamp damper =
      clamp_damper("suspension.damper_n_s_per_m", q.requested_damper_n_s_per_m, q.suspension_reduced_mass_kg, dt_s);
  const DamperClamp compressed = clamp_damper("suspension.compressed_damper_n_s_per_m",
                                              q.requested_compressed_damper_n_s_per_m, q.suspension_reduced_mass_kg, dt_s);
  const DamperClamp contact = clamp_damper("tyre.contact_damper_n_s_per_m", q.requested_contact_damper_n_s_per_m,
                                           designer.body.wheel_mass_kg, dt_s);
  // Outside the travel the physics adds both dampers and clamps the sum to the same limit each tick.
  const DamperClamp outside_travel =
      clamp_damper("suspension.outside_travel_damper_n_s_per_m", damper.effective_n_s_per_m + compressed.effective_n_s_per_m,
                   q.suspension_reduced_mass_kg, dt_s);
  result.clamps = {damper, compressed, contact, outside_travel};
  for (const auto& c : result.clamps) {
    if (c.binds) {
      result.binding_limits.push_back("damper clamp binds on " + c.parameter + ": requested " +
                                      format_short(c.requested_n_s_per_m) + " N s/m, limit m_eff/dt = " +
                                      format_short(c.limit_n_s_per_m) + " N s/m (m_eff " +
                                      format_short(c.effective_mass_kg) + " kg)");
    }
  }

  PhysicsParams& p = result.physics;
  fill_body(designer, p.body);
  const auto& s = designer.suspension;
  p.suspension.rest_length_m = q.rest_length_m;
  p.suspension.min_length_m = s.min_length_m;
  p.suspension.max_length_m = s.max_length_m;
  p.suspension.grounded_length_m = s.grounded_length_m;
  p.suspension.elasticity_n_per_m = q.elasticity_n_per_m;
  p.suspension.damper_n_s_per_m = damper.effective_n_s_per_m;
  p.suspension.compressed_elasticity_n_per_m = q.compressed_elasticity_n_per_m;
  p.suspension.compressed_damper_n_s_per_m = compressed.effective_n_s_per_m;
  const auto& t = designer.tyre;
  p.tyre.radius_m = t.radius_m;
  p.tyre.contact_stiffness_n_per_m = t.contact_stiffness_n_per_m;
  p.tyre.contact_damper_n_s_per_m = contact.effective_n_s_per_m;
  p.tyre.friction_coefficient = t.friction_coefficient;
  p.tyre.longitudinal_stiffness_n = t.longitudinal_stiffness_n;
  p.tyre.cornering_stiffness_n_per_rad = t.cornering_stiffness_n_per_rad;
  p.tyre.low_speed_m_per_s = t.low_speed_m_per_s;
  p.tyre.spin_inertia_kg_m2 = q.spin_inertia_kg_m2;
  fill_drivetrain(designer.drivetrain, p.drivetrain);
  p.gravity_m_per_s2 = kGravityMPerS2;
  p.tick_dt_s = dt_s;

  StabilityReport& st = result.stability;
  st.tick_dt_s = dt_s;
  st.requested = analyse_set(designer, q, damper.requested_n_s_per_m,
                             damper.requested_n_s_per_m + compressed.requested_n_s_per_m, contact.requested_n_s_per_m,
                             dt_s);
  st.effective = analyse_set(designer, q, damper.effective_n_s_per_m, outside_travel.effective_n_s_per_m,
                             contact.effective_n_s_per_m, dt_s);
  ride_mode(st.effective.normal.quarter_car, st.ride_frequency_hz, st.ride_damping_ratio);
  st.tread = analyse_tread_modes(p, dt_s);

  std::vector<Error> stability_errors;
  note_instability("requested", st.requested.normal, dt_s, result.binding_limits, nullptr);
  note_instability("requested", st.requested.compressed, dt_s, result.binding_limits, nullptr);
  note_instability("effective", st.effective.normal, dt_s, result.binding_limits, &stability_errors);
  note_instability("effective", st.effective.compressed, dt_s, result.binding_limits, &stability_errors);
  st.tread_stable = note_tread_instability(st.tread, dt_s, result.binding_limits, stability_errors);
  // A body box inside the road at rest is refused like an unstable tuning (clearance.hpp).
  const std::vector<Error> clearance_errors = validate_clearance(designer, kGravityMPerS2);
  for (const auto& e : clearance_errors) result.binding_limits.push_back(e.message);
  stability_errors.insert(stability_errors.end(), clearance_errors.begin(), clearance_errors.end());
  if (stability_errors.empty()) {
    result.ok = true;
  } else if (force) {
    result.ok = true;
    result.forced = true;
  } else {
    result.errors = stability_errors;
  }
  return result;
}

}  // namespace tunesim
