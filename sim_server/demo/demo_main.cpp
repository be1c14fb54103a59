// tunesim-demo: drives one lap of a track in-process (no server) and prints what a tuner looks
// at first: lap time, suspension use, airborne time, contact solver effort, limits that bound.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <variant>

#include "sim_server/config/data_path.hpp"
#include "sim_server/config/track_file.hpp"
#include "sim_server/config/tuning_file.hpp"
#include "sim_server/demo/lap_run.hpp"
#include "sim_server/tuning/solver.hpp"

using namespace tunesim;

int main(int argc, char** argv) {
  CLI::App app{"Drive one lap of a track with the path follower, offline, and print a lap report."};
  std::string track_path = default_data_path("tracks/gym.toml"), tuning_path = default_data_path("tunings/default.toml");
  double dt_s = 0.001, max_time_s = 300;
  bool json = false, force = false;
  app.add_option("--track", track_path, "track file (TOML)")->capture_default_str();
  app.add_option("--tuning", tuning_path, "designer tuning file (TOML)")->capture_default_str();
  app.add_option("--dt", dt_s, "tick length, s")->check(CLI::Range(1e-4, 0.01))->capture_default_str();
  app.add_option("--max-time", max_time_s, "give up after this much sim time, s")->capture_default_str();
  app.add_flag("--force", force, "accept a tuning the stability report calls unstable");
  app.add_flag("--json", json, "print one JSON object");
  CLI11_PARSE(app, argc, argv);

  auto track_or = load_track_file(track_path);
  if (auto* e = track_or.if_error()) {
    std::cerr << "error: " << e->message << "\n";
    return 2;
  }
  const Track& track = *track_or;
  auto designer_or = load_tuning_file(tuning_path);
  if (auto* e = designer_or.if_error()) {
    std::cerr << "error: " << e->message << "\n";
    return 2;
  }
  const SolveResult solved = solve(*designer_or, dt_s, force);
  if (!solved.ok) {
    for (const auto& e : solved.errors) std::cerr << "error: " << e.message << "\n";
    return 2;
  }
  if (!json) std::printf("driving one lap of %s (%.1f m) with %s ...\n", track.description().name.c_str(), track.length_m(), tuning_path.c_str());
  const LapSummary s = drive_lap(track, solved.physics, max_time_s);

  bool clamp_binds = false;
  for (const auto& c : solved.clamps) clamp_binds = clamp_binds || c.binds;
  const char* names[kWheelCount] = {"front_left", "front_right", "rear_left", "rear_right"};
  if (json) {
    nlohmann::json j;
    j["track"] = track.description().name;
    j["lap_completed"] = s.completed;
    j["lap_time_s"] = s.lap_time_s;
    j["ticks"] = s.ticks;
    j["max_speed_m_per_s"] = s.max_speed_m_per_s;
    for (int i = 0; i < kWheelCount; ++i) {
      j["wheels"][names[i]] = {{"max_compression", s.max_compression[i]},
                               {"min_suspension_length_m", s.min_suspension_length_m[i]},
                               {"airborne_fraction", s.airborne_fraction[i]}};
    }
    j["max_newton_iterations"] = s.max_newton_iterations;
    j["newton_failures"] = s.newton_failures;
    j["runtime_damper_clamp_ticks"] = s.damper_clamp_ticks;
    j["tuning_damper_clamp_binds"] = clamp_binds;
    j["tuning_stable"] = solved.stability.effective.stable && solved.stability.tread_stable;
    j["tuning_forced"] = solved.forced;
    j["gear_shifts"] = s.gear_shifts;
    j["blocker_hits"] = s.blocker_hits;
    j["grip_losses"] = s.grip_losses;
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("lap %s: %.3f s (%llu ticks), top speed %.1f m/s\n", s.completed ? "completed" : "NOT completed", s.lap_time_s,
                static_cast<unsigned long long>(s.ticks), s.max_speed_m_per_s);
    std::printf("%-12s %16s %18s %18s\n", "wheel", "max compression", "min length (m)", "airborne (%)");
    for (int i = 0; i < kWheelCount; ++i)
      std::printf("%-12s %16.3f %18.4f %18.3f\n", names[i], s.max_compression[i], s.min_suspension_length_m[i], 100 * s.airborne_fraction[i]);
    std::printf("largest Newton iteration count: %u (non-converged solves: %llu)\n", s.max_newton_iterations,
                static_cast<unsigned long long>(s.newton_failures));
    std::printf("damper clamp: %s in the tuning, bound at run time on %llu ticks\n", clamp_binds ? "binds" : "does not bind",
                static_cast<unsigned long long>(s.damper_clamp_ticks));
    const bool stable = solved.stability.effective.stable && solved.stability.tread_stable;
    std::printf("stability limit: %s\n",
                stable ? "not hit (every mode inside the RK4 region)" : "HIT (forced past an unstable mode)");
    std::printf("gear shifts %llu, blocker hits %llu, grip losses %llu\n", static_cast<unsigned long long>(s.gear_shifts),
                static_cast<unsigned long long>(s.blocker_hits), static_cast<unsigned long long>(s.grip_losses));
  }
  return s.completed ? 0 : 1;
}
