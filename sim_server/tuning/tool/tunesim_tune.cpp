// tunesim-tune: solves a tuning file into physics parameters and prints them with the stability
// report. Exit status: 0 solved (stable, or unstable with --force), 1 invalid input, 2 unstable.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <variant>

#include "sim_server/config/tuning_file.hpp"
#include "sim_server/config/tuning_json.hpp"
#include "sim_server/tuning/parameter_table.hpp"
#include "sim_server/tuning/set_parameter.hpp"
#include "sim_server/tuning/solver.hpp"

namespace {

using namespace tunesim;

constexpr int kExitInvalid = 1;
constexpr int kExitUnstable = 2;

std::string parameter_help() {
  std::ostringstream out;
  out << "\nDesigner parameters (TOML section.key, unit, default, range):\n";
  for (const auto& info : parameter_table()) {
    std::string def;
    if (info.kind == ParameterKind::kScalar) {
      def = format_number(info.default_value);
    } else {
      for (double v : info.default_values) append_item(def, format_number(v), ",");
      def = "[" + def + "] (" + std::to_string(info.min_count) + ".." + std::to_string(info.max_count) + " values)";
    }
    char line[512];
    std::snprintf(line, sizeof line, "  %-44s %-10s default %s, range %s\n      %s\n", info.key().c_str(),
                  info.unit.c_str(), def.c_str(), info.range_text().c_str(), info.description.c_str());
    out << line;
  }
  out << "\nExit status: 0 solved (stable, or unstable with --force), 1 invalid input, 2 unstable and refused.\n";
  return out.str();
}

void row(const char* name, double value, const char* unit) {
  std::printf("  %-42s %12.6g %s\n", name, value, unit);
}

void print_regime(const char* set, const RegimeReport& r) {
  std::printf("  %s %s regime (k %.6g N/m, c %.6g N s/m, kt %.6g N/m, ct %.6g N s/m): %s,\n"
              "    min RK4 margin %.5f, stable up to dt %.6g s\n",
              set, r.regime.c_str(), r.quarter_car.spring_n_per_m, r.quarter_car.damper_n_s_per_m,
              r.quarter_car.tyre_stiffness_n_per_m, r.quarter_car.tyre_damper_n_s_per_m,
              r.stable ? "stable" : "UNSTABLE", r.min_rk4_margin, r.max_stable_dt_s);
  for (const auto& m : r.modes) {
    std::printf("    %-5s %-11s lambda*dt = %+.5f%+.5fi  |R| = %.5f  margin %+.5f  f_n %.3f Hz  zeta %.3f  dt_max %.3g s%s\n",
                m.label.c_str(), m.oscillatory ? "oscillatory" : "overdamped", m.z_re, m.z_im, m.rk4_amplification,
                m.rk4_margin, m.natural_frequency_hz, m.damping_ratio, m.max_stable_dt_s, m.stable ? "" : "  UNSTABLE");
  }
  std::printf("    naive undamped bound dt 2pi/period < 2.828:");
  for (const auto& u : r.undamped_modes) std::printf(" %.4f (%.2f Hz)%s", u.omega_dt, u.frequency_hz, u.passes ? "" : " FAILS");
  std::printf(" -> %s\n", r.naive_bound_passes ? "passes" : "fails");
}

void print_human(const std::string& file, const SolveResult& r) {
  const auto& q = r.derived;
  const auto& p = r.physics;
  std::printf("tuning %s at tick dt %s s\n\nderived parameters\n", file.c_str(), format_number(p.tick_dt_s).c_str());
  row("rest_length_m", q.rest_length_m, "m");
  row("static_compression_m", q.static_compression_m, "m");
  row("elasticity_n_per_m", q.elasticity_n_per_m, "N/m");
  row("damper_n_s_per_m (effective)", p.suspension.damper_n_s_per_m, "N s/m");
  row("compressed_elasticity_n_per_m", q.compressed_elasticity_n_per_m, "N/m");
  row("compressed_damper_n_s_per_m (effective)", p.suspension.compressed_damper_n_s_per_m, "N s/m");
  row("contact_damper_n_s_per_m (effective)", p.tyre.contact_damper_n_s_per_m, "N s/m");
  row("quarter_mass_kg", q.quarter_mass_kg, "kg");
  row("suspension_reduced_mass_kg", q.suspension_reduced_mass_kg, "kg");
  row("spin_inertia_kg_m2", q.spin_inertia_kg_m2, "kg m^2");
  row("inertia_x_kg_m2", p.body.inertia_kg_m2.x(), "kg m^2");
  row("inertia_y_kg_m2", p.body.inertia_kg_m2.y(), "kg m^2");
  row("inertia_z_kg_m2", p.body.inertia_kg_m2.z(), "kg m^2");
  row("max_steer_angle_rad", p.drivetrain.max_steer_angle_rad, "rad");
  std::printf("\ndamper clamps (c dt / m_eff <= 1)\n");
  for (const auto& c : r.clamps) {
    std::printf("  %-44s requested %.6g, limit %.6g N s/m (m_eff %.6g kg): %s\n", c.parameter.c_str(),
                c.requested_n_s_per_m, c.limit_n_s_per_m, c.effective_mass_kg, c.binds ? "BINDS" : "free");
  }
  std::printf("\nstability of the quarter car under RK4 (|1 + z + z^2/2 + z^3/6 + z^4/24| <= 1, z = lambda dt)\n");
  print_regime("requested", r.stability.requested.normal);
  print_regime("requested", r.stability.requested.compressed);
  print_regime("effective", r.stability.effective.normal);
  print_regime("effective", r.stability.effective.compressed);
  std::printf("\nride (body mode): frequency %.3f Hz, damping ratio %.3f\n", r.stability.ride_frequency_hz,
              r.stability.ride_damping_ratio);
  std::printf("\nlimits that bind:%s\n", r.binding_limits.empty() ? " none" : "");
  for (const auto& l : r.binding_limits) std::printf("  %s\n", l.c_str());
  std::printf("\nverdict: %s\n", r.stability.effective.stable ? "stable"
                                 : r.forced                   ? "UNSTABLE (accepted with --force)"
                                                              : "UNSTABLE (refused; --force to accept)");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Solves a tunesim tuning file (designer parameters, TOML) into physics parameters and prints\n"
               "them with the damper clamps and the RK4 stability report of the quarter car."};
  std::string file;
  bool json_output = false;
  bool force = false;
  bool print_toml = false;
  double dt_s = kDefaultTickDtS;
  std::vector<std::string> assignments;
  app.add_option("FILE", file, "tuning file (TOML); missing keys take their defaults")->required();
  app.add_flag("--json", json_output, "print one JSON object: designer params, derived params, report");
  app.add_option("--dt", dt_s, "tick dt in s the dampers are clamped and stability checked for")
      ->capture_default_str();
  app.add_flag("--force", force, "accept a tuning whose effective parameters are unstable (exit 0)");
  app.add_option("--set", assignments, "override a parameter before solving, e.g. suspension.damping_factor=0.7 (repeatable)")
      ->allow_extra_args(false);
  app.add_flag("--print-toml", print_toml, "print the tuning as TOML (defaults filled in, overrides applied)");
  app.footer(parameter_help());
  CLI11_PARSE(app, argc, argv);

  auto loaded = load_tuning_file(file);
  if (auto* err = std::get_if<TuningFileError>(&loaded)) {
    if (json_output) {
      nlohmann::json out{{"ok", false}, {"errors", err->problems}};
      std::cout << out.dump(2) << "\n";
    }
    std::cerr << err->message << "\n";
    return kExitInvalid;
  }
  DesignerParams designer = std::get<DesignerParams>(loaded);
  for (const auto& a : assignments) {
    const std::string error = set_parameter_assignment(designer, a);
    if (!error.empty()) {
      if (json_output) std::cout << nlohmann::json{{"ok", false}, {"errors", {error}}}.dump(2) << "\n";
      std::cerr << "--set: " << error << "\n";
      return kExitInvalid;
    }
  }
  if (print_toml) {
    std::cout << tuning_to_toml(designer);
    return 0;
  }
  const SolveResult result = solve(designer, dt_s, force);
  const bool invalid = result.clamps.empty();
  if (json_output) {
    std::cout << solve_result_to_json(designer, result).dump(2) << "\n";
  } else if (!invalid) {
    print_human(file, result);
  }
  if (!result.ok) {
    for (const auto& e : result.errors) std::cerr << file << ": " << e.message << "\n";
    return invalid ? kExitInvalid : kExitUnstable;
  }
  return 0;
}
