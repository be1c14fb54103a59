// tunesim-tune: solves a tuning file into physics parameters and prints them with the stability
// report, the body's ground clearance, the damping ratio of each mode and advice for every limit
// that binds (how often it binds on the standard lap, driven in-process, what it costs, what to
// change). Exit status: 0 solved (stable, or refused and accepted with --force), 1 invalid input,
// 2 unstable, 3 body below the road at rest.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <variant>

#include "sim_server/config/data_path.hpp"
#include "sim_server/config/track_file.hpp"
#include "sim_server/config/tuning_file.hpp"
#include "sim_server/config/tuning_json.hpp"
#include "sim_server/demo/lap_run.hpp"
#include "sim_server/physics/tyre.hpp"
#include "sim_server/tuning/clearance.hpp"
#include "sim_server/tuning/limit_advice.hpp"
#include "sim_server/tuning/mode_damping.hpp"
#include "sim_server/tuning/parameter_table.hpp"
#include "sim_server/tuning/set_parameter.hpp"
#include "sim_server/tuning/solver.hpp"
#include "sim_server/tuning/tool/tuning_plot.hpp"

namespace {

using namespace tunesim;

constexpr int kExitInvalid = 1;
constexpr int kExitUnstable = 2;
constexpr int kExitBodyInRoad = 3;
constexpr double kLapMaxTimeS = 180;  // sim time before an unfinished lap is given up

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
  out << "\nExit status: 0 solved (stable, or refused and accepted with --force), 1 invalid input,\n"
         "2 unstable and refused, 3 body below the road at rest and refused.\n";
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
  // The tread's low-speed slip dampers: binding limits only the settling of a tread deflection at
  // walking pace (sim_server/physics/tyre.hpp), never grip at speed.
  const TreadCoefficients tread = tread_coefficients(p, p.tick_dt_s);
  for (const auto& [name, c] : {std::pair{"tyre_longitudinal_slope (C_x / v_low)", tread.damper_x},
                                std::pair{"tyre_lateral_slope (C_a / v_low)", tread.damper_y}})
    std::printf("  %-44s requested %.6g, limit %.6g N s/m: %s\n", name, c.requested, c.allowed,
                c.binds ? "BINDS (tread settling at low speed only; grip is not limited)" : "free");
  std::printf("\nstability of the quarter car under RK4 (|1 + z + z^2/2 + z^3/6 + z^4/24| <= 1, z = lambda dt)\n");
  print_regime("requested", r.stability.requested.normal);
  print_regime("requested", r.stability.requested.compressed);
  print_regime("effective", r.stability.effective.normal);
  print_regime("effective", r.stability.effective.compressed);
  std::printf("\nstability of the tyre treads under RK4 (spring at %.0f x the static load, effective dampers)\n",
              kMaxLoadRatio);
  for (const auto& t : r.stability.tread) {
    std::printf("  %-27s m %.6g kg, k %.6g N/m, c %.6g N s/m, at %.0f m/s: %s, min RK4 margin %.5f, stable up to dt %.3g s\n",
                t.name.c_str(), t.mass_kg, t.stiffness_n_per_m, t.damper_n_s_per_m, t.rolling_speed_m_per_s,
                t.stable ? "stable" : "UNSTABLE", t.min_rk4_margin, t.max_stable_dt_s);
    for (const auto& m : t.modes)
      std::printf("    %-11s lambda*dt = %+.5f%+.5fi  |R| = %.5f  f_n %.3f Hz  zeta %.3f%s\n",
                  m.oscillatory ? "oscillatory" : "overdamped", m.z_re, m.z_im, m.rk4_amplification,
                  m.natural_frequency_hz, m.damping_ratio, m.stable ? "" : "  UNSTABLE");
  }
  std::printf("\nride (body mode): frequency %.3f Hz, damping ratio %.3f\n", r.stability.ride_frequency_hz,
              r.stability.ride_damping_ratio);
}

void print_clearance(const DesignerParams& d, const BodyClearance& c) {
  std::printf("\nground clearance of the body box (flat ground, static tyre deflection %.4g m)\n",
              c.static_tyre_deflection_m);
  std::printf("  at rest (grounded_length_m %.4g m): centre of mass %.4g m, body underside %.4g m%s\n",
              d.suspension.grounded_length_m, c.com_height_idle_m, c.underside_idle_m,
              c.touches_at_rest ? "  BODY IN THE ROAD" : "");
  std::printf("  at full compression (min_length_m %.4g m): centre of mass %.4g m, body underside %.4g m%s\n",
              d.suspension.min_length_m, c.com_height_full_compression_m, c.underside_full_compression_m,
              c.scrapes_at_full_compression ? "  SCRAPES" : "");
  if (c.touches_at_rest) std::printf("  error: the body sits in the road at rest (what to change: advice below)\n");
  if (c.scrapes_at_full_compression) {
    std::printf("  warning: the body reaches the road at suspension length %.4g m, before the bump stop at %.4g m: it "
                "will scrape (advice below)\n",
                c.touch_length_m, d.suspension.min_length_m);
  }
}

void print_mode_damping(const DesignerParams& d, const SolveResult& r) {
  std::printf("\ndamping ratio by mode, zeta = c / (2 sqrt(k m)) with the mass the mode moves\n");
  for (const auto& m : mode_damping(d, r)) {
    std::printf("  %-19s %-17s %8.4g kg  k %10.6g N/m  c %9.6g N s/m (requested %9.6g)  zeta %.3f (requested %.3f)\n",
                m.mode.c_str(), m.moves.c_str(), m.mass_kg, m.stiffness_n_per_m, m.effective_damper_n_s_per_m,
                m.requested_damper_n_s_per_m, m.effective_ratio, m.requested_ratio);
  }
  std::printf("  compressed_damping_factor %.4g: zeta of the quarter body on the compressed spring alone; on the wheel\n"
              "    the same pair gives c_c / (2 sqrt(k_c m_w)) = f sqrt(M / (4 m_w)) = %.3f\n",
              d.suspension.compressed_damping_factor, compressed_pair_wheel_ratio(d, r));
}

void print_lap(const std::string& track, const LapLimitUse& lap) {
  std::printf("\nstandard lap (%s, path follower, in-process): %s in %.3f s (%llu ticks)\n", track.c_str(),
              lap.completed ? "completed" : "NOT completed", lap.lap_time_s, static_cast<unsigned long long>(lap.ticks));
  std::printf("  runtime damper clamp bound on %llu ticks; a wheel outside its travel on %llu ticks (%llu below "
              "min_length_m, %llu beyond max_length_m); shortest suspension %.4g m; grip losses %llu\n",
              static_cast<unsigned long long>(lap.damper_clamp_ticks),
              static_cast<unsigned long long>(lap.outside_travel_ticks),
              static_cast<unsigned long long>(lap.below_min_length_ticks),
              static_cast<unsigned long long>(lap.above_max_length_ticks), lap.min_suspension_length_m,
              static_cast<unsigned long long>(lap.grip_losses));
}

void print_advice(const SolveResult& r, const std::vector<LimitAdvice>& advice) {
  std::printf("\nlimits that bind:%s\n", r.binding_limits.empty() ? " none" : "");
  for (const auto& l : r.binding_limits) std::printf("  %s\n", l.c_str());
  std::printf("\nadvice:%s\n", advice.empty() ? " none" : "");
  for (const auto& a : advice) {
    std::printf("  %s: %s\n", a.limit.c_str(), a.summary.c_str());
    std::printf("    how often: %s\n", a.how_often.c_str());
    std::printf("    cost: %s\n", a.cost.c_str());
    for (const auto& c : a.changes) std::printf("    change: %s\n", c.c_str());
    if (!a.note.empty()) std::printf("    note: %s\n", a.note.c_str());
  }
}

const char* verdict(const SolveResult& r, const BodyClearance& c) {
  const bool stable = r.stability.effective.stable && r.stability.tread_stable;
  if (stable && !c.touches_at_rest) return "stable";
  if (r.forced) return stable ? "BODY IN THE ROAD (accepted with --force)" : "UNSTABLE (accepted with --force)";
  return stable ? "BODY IN THE ROAD (refused; --force to accept)" : "UNSTABLE (refused; --force to accept)";
}

// Drives the standard lap with the solved physics; the track reader's Error when the track is unreadable.
Result<LapLimitUse> drive_standard_lap(const std::string& track_path, const PhysicsParams& physics) {
  auto track_or = load_track_file(track_path);
  if (auto* e = track_or.if_error()) return *e;
  const LapSummary s = drive_lap(*track_or, physics, kLapMaxTimeS);
  LapLimitUse lap;
  lap.completed = s.completed;
  lap.lap_time_s = s.lap_time_s;
  lap.ticks = s.ticks;
  lap.damper_clamp_ticks = s.damper_clamp_ticks;
  lap.outside_travel_ticks = s.outside_travel_ticks;
  lap.below_min_length_ticks = s.below_min_length_ticks;
  lap.above_max_length_ticks = s.above_max_length_ticks;
  lap.min_suspension_length_m = *std::min_element(s.min_suspension_length_m.begin(), s.min_suspension_length_m.end());
  lap.grip_losses = s.grip_losses;
  return lap;
}

nlohmann::json extra_json(const DesignerParams& d, const SolveResult& r, const BodyClearance& c,
                          const std::optional<LapLimitUse>& lap, const std::vector<LimitAdvice>& advice) {
  nlohmann::json j;
  j["clearance"] = {{"static_tyre_deflection_m", c.static_tyre_deflection_m},
                    {"com_height_idle_m", c.com_height_idle_m},
                    {"com_height_full_compression_m", c.com_height_full_compression_m},
                    {"underside_idle_m", c.underside_idle_m},
                    {"underside_full_compression_m", c.underside_full_compression_m},
                    {"touch_length_m", c.touch_length_m},
                    {"touches_at_rest", c.touches_at_rest},
                    {"scrapes_at_full_compression", c.scrapes_at_full_compression}};
  nlohmann::json modes = nlohmann::json::object();
  for (const auto& m : mode_damping(d, r)) {
    modes[m.mode] = {{"moves", m.moves},
                     {"mass_kg", m.mass_kg},
                     {"stiffness_n_per_m", m.stiffness_n_per_m},
                     {"requested_damper_n_s_per_m", m.requested_damper_n_s_per_m},
                     {"effective_damper_n_s_per_m", m.effective_damper_n_s_per_m},
                     {"requested_damping_ratio", m.requested_ratio},
                     {"effective_damping_ratio", m.effective_ratio}};
  }
  j["mode_damping"] = modes;
  j["compressed_pair_wheel_damping_ratio"] = compressed_pair_wheel_ratio(d, r);
  if (lap) {
    j["lap"] = {{"completed", lap->completed},
                {"lap_time_s", lap->lap_time_s},
                {"ticks", lap->ticks},
                {"damper_clamp_ticks", lap->damper_clamp_ticks},
                {"outside_travel_ticks", lap->outside_travel_ticks},
                {"below_min_length_ticks", lap->below_min_length_ticks},
                {"above_max_length_ticks", lap->above_max_length_ticks},
                {"min_suspension_length_m", lap->min_suspension_length_m},
                {"grip_losses", lap->grip_losses}};
  } else {
    j["lap"] = nullptr;
  }
  nlohmann::json list = nlohmann::json::array();
  for (const auto& a : advice) {
    list.push_back({{"limit", a.limit},
                    {"summary", a.summary},
                    {"how_often", a.how_often},
                    {"cost", a.cost},
                    {"changes", a.changes},
                    {"note", a.note}});
  }
  j["advice"] = list;
  return j;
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
  app.add_flag("--force", force,
               "accept a tuning whose effective parameters are unstable or whose body sits below the road at rest "
               "(exit 0, with a warning)");
  std::string track_path = default_data_path("tracks/gym.toml");
  bool lap_on = false, lap_off = false;
  app.add_option("--track", track_path, "track of the standard lap")->capture_default_str();
  auto* lap_flag = app.add_flag("--lap", lap_on,
                                "drive the standard lap and count how often each limit binds (default: when a limit "
                                "binds and the track file is readable)");
  app.add_flag("--no-lap", lap_off, "never drive the lap")->excludes(lap_flag);
  app.add_option("--set", assignments, "override a parameter before solving, e.g. suspension.damping_factor=0.7 (repeatable)")
      ->allow_extra_args(false);
  std::string plot_path;
  std::string plot_size = "1200x900";
  app.add_option("--plot", plot_path,
                 "draw a PNG (gnuplot): the RK4 stability region with every quarter-car and tread mode's lambda dt, "
                 "and the quarter car's step response with overshoot and settle time");
  app.add_option("--plot-size", plot_size, "size of the --plot PNG, WIDTHxHEIGHT in pixels, each in [16, 10000]")
      ->capture_default_str();
  app.add_flag("--print-toml", print_toml, "print the tuning as TOML (defaults filled in, overrides applied)");
  app.footer(parameter_help());
  CLI11_PARSE(app, argc, argv);

  auto loaded = load_tuning_file(file);
  if (auto* err = loaded.if_error()) {
    if (json_output) {
      nlohmann::json errors = nlohmann::json::array();  // one problem per line of the message
      for (size_t at = 0; at <= err->message.size();) {
        const size_t end = std::min(err->message.find('\n', at), err->message.size());
        errors.push_back(err->message.substr(at, end - at));
        at = end + 1;
      }
      nlohmann::json out{{"ok", false}, {"errors", errors}};
      std::cout << out.dump(2) << "\n";
    }
    std::cerr << err->message << "\n";
    return kExitInvalid;
  }
  DesignerParams designer = *loaded;
  for (const auto& a : assignments) {
    const std::string error = set_parameter_assignment(designer, a).message();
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
  if (invalid) {
    if (json_output) std::cout << solve_result_to_json(designer, result).dump(2) << "\n";
    for (const auto& e : result.errors) std::cerr << file << ": " << e.message << "\n";
    return kExitInvalid;
  }
  if (!plot_path.empty()) {
    int width = 0, height = 0;
    char tail = 0;
    std::string error;
    if (std::sscanf(plot_size.c_str(), "%dx%d%c", &width, &height, &tail) != 2)
      error = "--plot-size = '" + plot_size + "' is not WIDTHxHEIGHT (e.g. 1200x900)";
    else
      error = plot_tuning(plot_path, "tunesim-tune " + file + " (tick dt " + format_number(dt_s) + " s)", result,
                          kGravityMPerS2, width, height)
                  .message();
    if (!error.empty()) {
      std::cerr << "--plot: " << error << "\n";
      return kExitInvalid;
    }
  }
  const BodyClearance clearance = body_clearance(designer, kGravityMPerS2);
  bool any_binds = !result.binding_limits.empty() || clearance.scrapes_at_full_compression;
  for (const auto& c : result.clamps) any_binds = any_binds || c.binds;
  std::optional<LapLimitUse> lap;
  std::string lap_note;
  if (result.ok && !lap_off && (lap_on || (any_binds && std::ifstream(track_path).good()))) {
    if (auto driven = drive_standard_lap(track_path, result.physics); driven)
      lap = std::move(*driven);
    else
      lap_note = driven.error().message;
    if (!lap && lap_on) {
      std::cerr << "--lap: " << lap_note << "\n";
      return kExitInvalid;
    }
  } else if (!result.ok) {
    lap_note = "refused tunings are not driven";
  } else if (!lap_off && any_binds) {
    lap_note = track_path + " not found (--track)";
  }
  const std::vector<LimitAdvice> advice = advise_limits(designer, result, clearance, lap ? &*lap : nullptr);
  if (json_output) {
    nlohmann::json out = solve_result_to_json(designer, result);
    out.update(extra_json(designer, result, clearance, lap, advice));
    std::cout << out.dump(2) << "\n";
  } else {
    print_human(file, result);
    print_clearance(designer, clearance);
    print_mode_damping(designer, result);
    if (lap) {
      print_lap(track_path, *lap);
    } else if (!lap_note.empty()) {
      std::printf("\nstandard lap not driven: %s\n", lap_note.c_str());
    }
    print_advice(result, advice);
    std::printf("\nverdict: %s\n", verdict(result, clearance));
  }
  if (result.forced && clearance.touches_at_rest) {
    std::cerr << file << ": warning: accepted with --force although the body sits "
              << format_short(-clearance.underside_idle_m) << " m below the road at rest\n";
  }
  if (!result.ok) {
    for (const auto& e : result.errors) std::cerr << file << ": " << e.message << "\n";
    return result.stability.effective.stable && result.stability.tread_stable ? kExitBodyInRoad : kExitUnstable;
  }
  return 0;
}
