// tunesim-eval-bench: manoeuvre evaluations per second on one core, as tunesim-eval runs them
// (run + metrics, the track and tuning loaded once), and whether every repeat gave the same
// metric bytes. Prints figures; asserts nothing.
#include <CLI/CLI.hpp>
#include <ctime>
#include <iostream>
#include <nlohmann/json.hpp>

#include "sim_server/config/data_path.hpp"
#include "sim_server/config/manoeuvre_setup.hpp"
#include "sim_server/config/tuning_file.hpp"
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
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Manoeuvre evaluations per second on one core (default: the gym lap)."};
  std::string manoeuvre = "lap", tuning = default_data_path("tunings/default.toml"), dir = default_data_path("manoeuvres");
  int count = 20;
  bool json = false;
  app.add_option("manoeuvre", manoeuvre, "manoeuvre name or path")->capture_default_str();
  app.add_option("--tuning", tuning, "designer tuning file")->capture_default_str();
  app.add_option("--count", count, "evaluations")->check(CLI::Range(1, 100000))->capture_default_str();
  app.add_flag("--json", json, "print one JSON object");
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
    const RunResult r = run_manoeuvre(s.manoeuvre, s.track, solved.physics);
    const std::string m = metrics_json(s.manoeuvre.name, compute_metrics(s.manoeuvre, r.trace, solved.physics));
    if (i == 0) first = m;
    identical = identical && m == first;
    sim_s = r.trace.samples.empty() ? 0 : r.trace.samples.back().t_s;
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
  if (json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << s.manoeuvre.name << ": " << count << " evaluations of " << sim_s << " s simulated: " << count / wall
              << " per second wall, " << count / cpu << " per CPU second (one core), "
              << count * sim_s / solved.physics.tick_dt_s / cpu << " ticks per CPU second; metrics identical on every run: "
              << (identical ? "yes" : "NO") << "\n";
  }
  return identical ? 0 : 1;
}
