// tunesim-bench: ticks per second of the car running as fast as possible on the gym circuit
// (driven by the path follower at 100 Hz, like a scripted client), and the cost per tick split
// into contact, forces and integration. Prints figures; asserts nothing.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <variant>
#include <vector>

#include "sim_server/config/data_path.hpp"
#include "sim_server/config/sim_setup.hpp"
#include "sim_server/core/det_math.hpp"
#include "sim_server/config/track_file.hpp"
#include "sim_server/config/tuning_file.hpp"
#include "sim_server/core/world_step.hpp"
#include "sim_server/driver/path_follower.hpp"
#include "sim_server/physics/car_physics.hpp"
#include "sim_server/tuning/solver.hpp"

using namespace tunesim;
using Clock = std::chrono::steady_clock;

namespace {

struct RunFigures {
  double ticks_per_s = 0;      // wall clock
  double cpu_ticks_per_s = 0;  // this thread's CPU time: robust to a shared, busy machine
  PhysicsTimings split;
};

double thread_cpu_s() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

RunFigures run(const Track& track, const PhysicsParams& params, uint64_t ticks, bool split) {
  World w = make_world(track, params);
  std::optional<PathFollower> driver(std::in_place, track);
  TickInputs in;
  TickReport report;
  RunFigures f;
  double stepping_s = 0, cpu_s = 0;
  for (uint64_t done = 0; done < ticks;) {
    if (done % 10 == 0) in.values = driver->drive(observe(w.car));
    const uint64_t burst = std::min<uint64_t>(10, ticks - done);
    const auto t0 = Clock::now();
    const double c0 = thread_cpu_s();
    for (uint64_t i = 0; i < burst; ++i) {
      if (split) {
        step_car(w.car, w.params, track, in.values, w.params.tick_dt_s, report, &f.split);
        ++w.tick;
        report.events.clear();
      } else {
        step_world(w, track, in, report);
      }
    }
    cpu_s += thread_cpu_s() - c0;
    stepping_s += std::chrono::duration<double>(Clock::now() - t0).count();
    done += burst;
    if (driver->lap_completed()) { w = make_world(track, params); driver.emplace(track); }
  }
  f.ticks_per_s = ticks / stepping_s;
  f.cpu_ticks_per_s = ticks / cpu_s;
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Measure simulation speed: ticks/s as fast as possible on the gym circuit, and cost per tick."};
  std::string track_path = default_data_path("tracks/gym.toml"), tuning_path = default_data_path("tunings/default.toml");
  uint64_t ticks = 300000;
  int repeats = 5;
  bool json = false;
  app.add_option("--track", track_path, "track file")->capture_default_str();
  app.add_option("--tuning", tuning_path, "tuning file")->capture_default_str();
  app.add_option("--ticks", ticks, "ticks per run")->check(CLI::Range(1000, 100000000))->capture_default_str();
  app.add_option("--repeats", repeats, "runs; the median is reported")->check(CLI::Range(1, 100))->capture_default_str();
  app.add_flag("--json", json, "print one JSON object");
  CLI11_PARSE(app, argc, argv);

  auto setup_or = load_sim_setup(track_path, tuning_path);
  if (auto* e = setup_or.if_error()) { std::cerr << "error: " << e->message << "\n"; return 2; }
  const SimSetup& setup = *setup_or;
  const Track& track = setup.track;
  const SolveResult& solved = setup.solved;

  std::vector<double> rates, cpu_rates, contact, forces, integration;
  for (int r = 0; r < repeats; ++r) {
    if (!json) std::fprintf(stderr, "run %d/%d ...\n", r + 1, repeats);
    const RunFigures plain = run(track, solved.physics, ticks, false);
    rates.push_back(plain.ticks_per_s);
    cpu_rates.push_back(plain.cpu_ticks_per_s);
    const RunFigures s = run(track, solved.physics, ticks, true);
    contact.push_back(s.split.contact_ns / double(ticks));
    forces.push_back(s.split.forces_ns / double(ticks));
    integration.push_back(s.split.integration_ns / double(ticks));
  }
  auto median = [](std::vector<double> v) { std::sort(v.begin(), v.end()); return v[v.size() / 2]; };
  const double tps = median(rates);
  if (json) {
    nlohmann::json j;
    j["ticks_per_s"] = tps;
    j["math"] = det::kMathSource;  // SLEEF, or libm in a TUNESIM_LIBM_MATH build (bench/math_ab_bench.sh)
    j["cpu_ticks_per_s"] = median(cpu_rates);
    j["real_time_factor"] = tps * solved.physics.tick_dt_s;
    j["tick_cost_us"] = 1e6 / tps;
    j["contact_ns_per_tick"] = median(contact);
    j["forces_ns_per_tick"] = median(forces);
    j["integration_ns_per_tick"] = median(integration);
    j["ticks_per_run"] = ticks;
    j["runs"] = repeats;
    j["min_ticks_per_s"] = *std::min_element(rates.begin(), rates.end());
    j["max_ticks_per_s"] = *std::max_element(rates.begin(), rates.end());
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("math: %s\n", det::kMathSource);
    std::printf("ticks/s (median of %d runs of %llu ticks): %.0f  (%.0fx real time, %.2f us/tick)\n", repeats,
                static_cast<unsigned long long>(ticks), tps, tps * solved.physics.tick_dt_s, 1e6 / tps);
    std::printf("  range: %.0f .. %.0f; per CPU second of the sim thread: %.0f ticks/s\n", *std::min_element(rates.begin(), rates.end()),
                *std::max_element(rates.begin(), rates.end()), median(cpu_rates));
    std::printf("cost per tick (median, timed run): contact %.0f ns, forces %.0f ns, integration %.0f ns\n",
                median(contact), median(forces), median(integration));
  }
  return 0;
}
