#include "sim_server/config/tuning_json.hpp"

#include <type_traits>

#include "sim_server/physics/tyre.hpp"
#include "sim_server/tuning/parameter_table.hpp"

namespace tunesim {
namespace {

using nlohmann::json;

json vec3_json(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

json mode_json(const ModeReport& m) {
  return {{"label", m.label},
          {"oscillatory", m.oscillatory},
          {"eigenvalue_re_per_s", m.eigenvalue_re_per_s},
          {"eigenvalue_im_per_s", m.eigenvalue_im_per_s},
          {"lambda_dt_re", m.z_re},
          {"lambda_dt_im", m.z_im},
          {"rk4_amplification", m.rk4_amplification},
          {"rk4_margin", m.rk4_margin},
          {"natural_frequency_hz", m.natural_frequency_hz},
          {"damped_frequency_hz", m.damped_frequency_hz},
          {"damping_ratio", m.damping_ratio},
          {"max_stable_dt_s", m.max_stable_dt_s},
          {"stable", m.stable}};
}

json regime_json(const RegimeReport& r) {
  json modes = json::array();
  for (const auto& m : r.modes) modes.push_back(mode_json(m));
  json undamped = json::array();
  for (const auto& u : r.undamped_modes) {
    undamped.push_back({{"omega_rad_per_s", u.omega_rad_per_s},
                        {"frequency_hz", u.frequency_hz},
                        {"dt_2pi_over_period", u.omega_dt},
                        {"passes", u.passes}});
  }
  const auto& q = r.quarter_car;
  return {{"quarter_car",
           {{"sprung_mass_kg", q.sprung_mass_kg},
            {"wheel_mass_kg", q.wheel_mass_kg},
            {"spring_n_per_m", q.spring_n_per_m},
            {"damper_n_s_per_m", q.damper_n_s_per_m},
            {"tyre_stiffness_n_per_m", q.tyre_stiffness_n_per_m},
            {"tyre_damper_n_s_per_m", q.tyre_damper_n_s_per_m}}},
          {"modes", modes},
          {"min_rk4_margin", r.min_rk4_margin},
          {"max_stable_dt_s", r.max_stable_dt_s},
          {"stable", r.stable},
          {"naive_undamped_modes", undamped},
          {"naive_bound_passes", r.naive_bound_passes}};
}

json tread_json(const std::vector<TreadModeReport>& treads) {
  json out = json::array();
  for (const auto& t : treads) {
    json modes = json::array();
    for (const auto& m : t.modes) modes.push_back(mode_json(m));
    out.push_back({{"name", t.name},
                   {"mass_kg", t.mass_kg},
                   {"stiffness_n_per_m", t.stiffness_n_per_m},
                   {"damper_n_s_per_m", t.damper_n_s_per_m},
                   {"rolling_speed_m_per_s", t.rolling_speed_m_per_s},
                   {"modes", modes},
                   {"min_rk4_margin", t.min_rk4_margin},
                   {"max_stable_dt_s", t.max_stable_dt_s},
                   {"stable", t.stable}});
  }
  return out;
}

json set_json(const ParameterSetStability& s) {
  return {{"normal", regime_json(s.normal)}, {"compressed", regime_json(s.compressed)}, {"stable", s.stable}};
}

json physics_json(const PhysicsParams& params) {
  PhysicsParams copy = params;
  json out = json::object();
  for_each_field(copy, [&](const std::string& name, auto& value) { out[name] = value; });
  return out;
}

}  // namespace

json designer_to_json(const DesignerParams& params) {
  json out = json::object();
  for (const auto& section : parameter_sections()) out[section] = json::object();
  for (const auto& info : parameter_table()) {
    if (info.kind == ParameterKind::kScalar) {
      out[info.section][info.name] = info.get(params);
    } else {
      out[info.section][info.name] = info.get_array(params);
    }
  }
  return out;
}

json solve_result_to_json(const DesignerParams& designer, const SolveResult& result) {
  json out;
  out["ok"] = result.ok;
  out["forced"] = result.forced;
  out["tick_dt_s"] = result.physics.tick_dt_s;
  out["gravity_m_per_s2"] = kGravityMPerS2;
  out["designer"] = designer_to_json(designer);
  json errors = json::array();
  for (const auto& e : result.errors) {
    errors.push_back({{"parameter", e.field}, {"value", e.value}, {"allowed", e.range}, {"message", e.message}});
  }
  out["errors"] = errors;
  if (result.clamps.empty()) return out;  // invalid input: nothing was derived

  const auto& q = result.derived;
  const auto& p = result.physics;
  json mounts = json::array();
  for (const auto& m : p.body.mount_m) mounts.push_back(vec3_json(m));
  out["tick_dt_s"] = p.tick_dt_s;
  out["derived"] = {
      {"rest_length_m", q.rest_length_m},
      {"static_compression_m", q.static_compression_m},
      {"static_load_per_wheel_n", q.static_load_per_wheel_n},
      {"quarter_mass_kg", q.quarter_mass_kg},
      {"suspension_reduced_mass_kg", q.suspension_reduced_mass_kg},
      {"elasticity_n_per_m", q.elasticity_n_per_m},
      {"compressed_elasticity_n_per_m", q.compressed_elasticity_n_per_m},
      {"requested_damper_n_s_per_m", q.requested_damper_n_s_per_m},
      {"damper_n_s_per_m", p.suspension.damper_n_s_per_m},
      {"requested_compressed_damper_n_s_per_m", q.requested_compressed_damper_n_s_per_m},
      {"compressed_damper_n_s_per_m", p.suspension.compressed_damper_n_s_per_m},
      {"requested_contact_damper_n_s_per_m", q.requested_contact_damper_n_s_per_m},
      {"contact_damper_n_s_per_m", p.tyre.contact_damper_n_s_per_m},
      {"spin_inertia_kg_m2", q.spin_inertia_kg_m2},
      {"half_extents_m", vec3_json(p.body.half_extents_m)},
      {"inertia_kg_m2", vec3_json(p.body.inertia_kg_m2)},
      {"mount_positions_m", mounts},
      {"max_steer_angle_rad", p.drivetrain.max_steer_angle_rad},
      {"ride_frequency_hz", result.stability.ride_frequency_hz},
      {"ride_damping_ratio", result.stability.ride_damping_ratio}};
  json clamps = json::array();
  for (const auto& c : result.clamps) {
    clamps.push_back({{"parameter", c.parameter},
                      {"requested_n_s_per_m", c.requested_n_s_per_m},
                      {"effective_mass_kg", c.effective_mass_kg},
                      {"limit_n_s_per_m", c.limit_n_s_per_m},
                      {"effective_n_s_per_m", c.effective_n_s_per_m},
                      {"binds", c.binds}});
  }
  out["damper_clamps"] = clamps;
  // The tread's low-speed slip dampers C / v_low (sim_server/physics/tyre.hpp): a binding one
  // limits only how fast a deflection settles at walking pace, never grip at speed.
  const TreadCoefficients tread = tread_coefficients(p, p.tick_dt_s);
  json slopes = json::array();
  for (const auto& [name, c] : {std::pair{"tyre_longitudinal_slope", tread.damper_x}, std::pair{"tyre_lateral_slope", tread.damper_y}})
    slopes.push_back({{"clamp", name}, {"requested_n_s_per_m", c.requested}, {"limit_n_s_per_m", c.allowed},
                      {"effective_n_s_per_m", c.effective}, {"binds", c.binds}});
  out["tyre_slope_clamps"] = slopes;
  const auto& st = result.stability;
  out["stability"] = {{"rk4_real_axis_limit", kRk4RealAxisLimit},
                      {"naive_undamped_bound", kNaiveUndampedBound},
                      {"requested", set_json(st.requested)},
                      {"effective", set_json(st.effective)},
                      {"ride_frequency_hz", st.ride_frequency_hz},
                      {"ride_damping_ratio", st.ride_damping_ratio},
                      {"tread", tread_json(st.tread)},
                      {"tread_stable", st.tread_stable}};
  out["binding_limits"] = result.binding_limits;
  out["physics"] = physics_json(p);
  return out;
}

}  // namespace tunesim
