// tunesim-eval-bench: manoeuvre evaluations per second on one core, as tunesim-eval runs them
// (run + metrics, the track and tuning loaded once), and whether every repeat gave the same
// metric bytes. With --breakdown, where an evaluation's CPU time goes beyond the ticks: the same
// run's ticks replayed alone, its driver alone on the observations it saw, and its metrics, each
// timed on its own (medians); the rest (trace recording, set-up) is the difference.
// Prints figures; asserts nothing.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <ctime>
#include <iostream>
#include <nlohmann/json.hpp>

#include "sim_server/config/data_path.hpp"
#include "sim_server/config/manoeuvre_setup.hpp"
#include "sim_server/config/tuning_file.hpp"
#include "sim_server/core/world_step.hpp"
#include "sim_server/driver/path_follower.hpp"
#include "sim_server/study/metrics.hpp"
#include "sim_server/study/report.hpp"
#include "sim_server/study/runner.hpp"
#include "sim_server/tuning/solver.hpp"

using namespace tunesim;

namespace {
double seconds(clockid_t id) {
  timespec t{};
  clock_gettime(id, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

template <class F>
double cpu_s_of(F&& f) {
  const double c0 = seconds(CLOCK_THREAD_CPUTIME_ID);
  f();
  return seconds(CLOCK_THREAD_CPUTIME_ID) - c0;
}

// Median CPU seconds per evaluation: the whole one, and its parts each on their own.
struct Breakdown {
  double full_s = 0, ticks_s = 0, driver_s = 0, metrics_s = 0;
  size_t ticks = 0;
};

Breakdown breakdown(const ManoeuvreSetup& s, const PhysicsParams& physics, int count) {
  Breakdown b;
  std::vector<InputValues> inputs;
  // The shipped manoeuvres start where the track allows (value() asserts it).
  const Trace recorded = run_manoeuvre(s.manoeuvre, s.track, physics, nullptr, &inputs).value();
  b.ticks = inputs.size();
  // The observations the driver saw: the same ticks replayed (step_world is deterministic).
  std::vector<DriverObservation> seen;
  double start_speed = 0;
  {
    World w = make_world(s.track, physics);
    start_speed = place_car(s.manoeuvre, s.track, w).value();
    TickInputs in;
    TickReport report;
    for (const InputValues& v : inputs) {
      seen.push_back(observe(w.car));
      in.values = v;
      step_world(w, s.track, in, report);
    }
  }
  const bool driven = s.manoeuvre.driver.mode == DriverMode::PathFollower;
  std::vector<double> full, ticks, driver, metrics;
  for (int i = 0; i < count; ++i) {
    full.push_back(cpu_s_of([&] {
      const Trace r = run_manoeuvre(s.manoeuvre, s.track, physics).value();
      metrics_json(s.manoeuvre.name, compute_metrics(s.manoeuvre, r, physics));
    }));
    ticks.push_back(cpu_s_of([&] {
      World w = make_world(s.track, physics);
      (void)place_car(s.manoeuvre, s.track, w);
      TickInputs in;
      TickReport report;
      for (const InputValues& v : inputs) {
        in.values = v;
        step_world(w, s.track, in, report);
      }
    }));
    if (driven) {
      driver.push_back(cpu_s_of([&] {
        PathFollower f(s.track, follower_settings(s.manoeuvre, physics, start_speed));
        double sink = 0;
        for (const DriverObservation& o : seen) sink += f.drive(o).steer;
        volatile double keep = sink;
        (void)keep;
      }));
    }
    metrics.push_back(cpu_s_of([&] { metrics_json(s.manoeuvre.name, compute_metrics(s.manoeuvre, recorded, physics)); }));
  }
  b.full_s = median(full);
  b.ticks_s = median(ticks);
  b.driver_s = driven ? median(driver) : 0;
  b.metrics_s = median(metrics);
  return b;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Manoeuvre evaluations per second on one core (default: the gym lap)."};
  std::string manoeuvre = "lap", tuning = default_data_path("tunings/default.toml"), dir = default_data_path("manoeuvres");
  int count = 20;
  bool json = false, split = false;
  app.add_option("manoeuvre", manoeuvre, "manoeuvre name or path")->capture_default_str();
  app.add_option("--tuning", tuning, "designer tuning file")->capture_default_str();
  app.add_option("--count", count, "evaluations")->check(CLI::Range(1, 100000))->capture_default_str();
  app.add_flag("--json", json, "print one JSON object");
  app.add_flag("--breakdown", split, "also time the run's ticks, driver and metrics on their own (CPU, medians)");
  CLI11_PARSE(app, argc, argv);

  auto setup_or = load_manoeuvre_setup(manoeuvre, dir);
  if (auto* e = setup_or.if_error()) {
    std::cerr << "error: " << e->message << "\n";
    return 2;
  }
  const ManoeuvreSetup& s = *setup_or;
  auto designer = load_tuning_file(tuning);
  if (auto* e = designer.if_error()) {
    std::cerr << "error: " << e->message << "\n";
    return 2;
  }
  const SolveResult solved = solve(*designer);
  if (!solved.ok) {
    std::cerr << "error: " << tuning << " does not solve\n";
    return 2;
  }

  std::string first;
  bool identical = true;
  double sim_s = 0;
  const double wall0 = seconds(CLOCK_MONOTONIC), cpu0 = seconds(CLOCK_THREAD_CPUTIME_ID);
  for (int i = 0; i < count; ++i) {
    const Trace r = run_manoeuvre(s.manoeuvre, s.track, solved.physics).value();
    const std::string m = metrics_json(s.manoeuvre.name, compute_metrics(s.manoeuvre, r, solved.physics));
    if (i == 0) first = m;
    identical = identical && m == first;
    sim_s = r.samples.empty() ? 0 : r.samples.back().t_s;
  }
  const double wall = seconds(CLOCK_MONOTONIC) - wall0, cpu = seconds(CLOCK_THREAD_CPUTIME_ID) - cpu0;
  nlohmann::ordered_json j;
  j["manoeuvre"] = s.manoeuvre.name;
  j["evaluations"] = count;
  j["simulated_s_each"] = sim_s;
  j["evaluations_per_s_wall"] = count / wall;
  j["evaluations_per_cpu_s"] = count / cpu;
  j["ticks_per_cpu_s"] = count * sim_s / solved.physics.tick_dt_s / cpu;
  j["identical_metrics"] = identical;
  Breakdown b;
  if (split) {
    b = breakdown(s, solved.physics, count);
    const double ms = 1e3;
    nlohmann::ordered_json parts;
    parts["evaluation_cpu_ms"] = b.full_s * ms;
    parts["ticks_cpu_ms"] = b.ticks_s * ms;
    parts["driver_cpu_ms"] = b.driver_s * ms;
    parts["metrics_cpu_ms"] = b.metrics_s * ms;
    parts["rest_cpu_ms"] = (b.full_s - b.ticks_s - b.driver_s - b.metrics_s) * ms;
    parts["ticks"] = b.ticks;
    parts["ticks_alone_evaluations_per_cpu_s"] = 1 / b.ticks_s;
    j["breakdown"] = parts;
  }
  if (json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << s.manoeuvre.name << ": " << count << " evaluations of " << sim_s << " s simulated: " << count / wall
              << " per second wall, " << count / cpu << " per CPU second (one core), "
              << count * sim_s / solved.physics.tick_dt_s / cpu << " ticks per CPU second; metrics identical on every run: "
              << (identical ? "yes" : "NO") << "\n";
    if (split) {
      auto part = [&](const char* name, double t) {
        std::cout << "  " << name << ": " << t * 1e3 << " ms CPU (" << 100 * t / b.full_s << " %)\n";
      };
      std::cout << "breakdown per evaluation (medians of " << count << "; each part timed on its own):\n";
      part("whole evaluation", b.full_s);
      part("ticks alone (step_world on the run's inputs)", b.ticks_s);
      part("driver alone (drive() on the run's observations)", b.driver_s);
      part("metrics (compute_metrics + JSON)", b.metrics_s);
      part("rest (trace recording, observe, set-up)", b.full_s - b.ticks_s - b.driver_s - b.metrics_s);
      std::cout << "  ticks alone: " << 1 / b.ticks_s << " evaluations per CPU second, "
                << static_cast<double>(b.ticks) / b.ticks_s << " ticks per CPU second\n";
    }
  }
  return identical ? 0 : 1;
}
