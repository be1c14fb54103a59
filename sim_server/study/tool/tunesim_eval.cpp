// tunesim-eval: runs a manoeuvre (data/manoeuvres/NAME.toml or a path) in-process for one or
// more tunings and prints its metrics; with two or more, side by side with the differences.
// Bit-identical on every run: the simulation has no clock and no randomness.
#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>
#include <variant>

#include "sim_server/config/data_path.hpp"
#include "sim_server/config/manoeuvre_setup.hpp"
#include "sim_server/config/tuning_file.hpp"
#include "sim_server/study/metric_names.hpp"
#include "sim_server/study/metrics.hpp"
#include "sim_server/study/report.hpp"
#include "sim_server/study/runner.hpp"
#include "sim_server/study/tool/telemetry_plot.hpp"
#include "sim_server/tuning/set_parameter.hpp"
#include "sim_server/tuning/solver.hpp"

using namespace tunesim;

namespace {
constexpr int kExitInvalid = 2;  // bad manoeuvre, tuning, --set or option value
constexpr int kExitRun = 3;      // the manoeuvre cannot start on its track, or an output cannot be written
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "Run a manoeuvre in-process (as fast as the physics goes, bit-identical on every run) and print its metrics.\n"
      "With two or more --tuning files the metrics are printed side by side with the differences to the first."};
  std::string manoeuvre_arg, manoeuvre_dir = default_data_path("manoeuvres"), telemetry_path, plot_path;
  std::vector<std::string> tunings, assignments;
  double rate_hz = 100, dt_s = kDefaultTickDtS;
  bool json = false, force = false, list_metrics = false;
  app.add_option("manoeuvre", manoeuvre_arg, "a manoeuvre name in --manoeuvre-dir (settle, bump, banked_hairpin, launch, braking, "
                                             "step_steer, lap) or a path to a manoeuvre file");
  app.add_option("--tuning", tunings, "designer tuning file (TOML); repeat to compare (default data/tunings/default.toml)")
      ->allow_extra_args(false);
  app.add_option("--set", assignments, "override a parameter of every tuning before solving, e.g. suspension.damping_factor=0.7 (repeatable)")
      ->allow_extra_args(false);
  app.add_flag("--json", json, "print one JSON object (metrics; with several tunings runs and differences)");
  app.add_option("--telemetry", telemetry_path, "write the telemetry of every run as CSV (column run = tuning file)");
  app.add_option("--rate", rate_hz, "telemetry samples per second of sim time")->check(CLI::Range(0.1, 100000.0))->capture_default_str();
  app.add_option("--plot", plot_path, "overlay the runs' telemetry in a PNG: suspension compression per wheel, speed, normal force (gnuplot)");
  app.add_option("--manoeuvre-dir", manoeuvre_dir, "where manoeuvre names are looked up")->capture_default_str();
  app.add_option("--dt", dt_s, "tick length, s")->check(CLI::Range(1e-4, 0.01))->capture_default_str();
  app.add_flag("--force", force, "accept a tuning the stability report calls unstable");
  app.add_flag("--list-metrics", list_metrics, "print every metric name a manoeuvre file may ask for, and exit");
  app.footer("Exit status: 0 metrics printed; 2 invalid manoeuvre, tuning, --set or option; 3 the run or an output failed.\n"
             "Manoeuvre file format: data/manoeuvres/README.md.");
  CLI11_PARSE(app, argc, argv);

  if (list_metrics) {
    for (const MetricInfo& m : kMetricInfos) std::cout << m.name << "  " << m.meaning << "\n";
    return 0;
  }
  if (manoeuvre_arg.empty()) {
    std::cerr << "error: MANOEUVRE is required (a name in " << manoeuvre_dir << " or a path); see --help\n";
    return kExitInvalid;
  }
  if (tunings.empty()) tunings.push_back(default_data_path("tunings/default.toml"));

  auto setup_or = load_manoeuvre_setup(manoeuvre_arg, manoeuvre_dir);
  if (auto* e = setup_or.if_error()) {
    std::cerr << "error: " << e->message << "\n";
    return kExitInvalid;
  }
  const ManoeuvreSetup& setup = *setup_or;

  std::vector<PhysicsParams> physics;
  for (const std::string& file : tunings) {
    auto designer_or = load_tuning_file(file);
    if (auto* e = designer_or.if_error()) {
      std::cerr << "error: " << e->message << "\n";
      return kExitInvalid;
    }
    DesignerParams designer = *designer_or;
    for (const std::string& a : assignments) {
      if (const std::string e = set_parameter_assignment(designer, a).message(); !e.empty()) {
        std::cerr << "error: --set " << a << ": " << e << "\n";
        return kExitInvalid;
      }
    }
    const SolveResult solved = solve(designer, dt_s, force);
    if (!solved.ok) {
      for (const auto& e : solved.errors) std::cerr << "error: " << file << ": " << e.message << "\n";
      return kExitInvalid;
    }
    physics.push_back(solved.physics);
  }

  std::vector<Trace> traces;
  std::vector<NamedRun> runs;
  for (size_t k = 0; k < tunings.size(); ++k) {
    Result<Trace> r = run_manoeuvre(setup.manoeuvre, setup.track, physics[k]);
    if (auto* e = r.if_error()) {
      std::cerr << "error: " << manoeuvre_arg << ": " << e->message << "\n";
      return kExitRun;
    }
    runs.push_back({tunings[k], compute_metrics(setup.manoeuvre, *r, physics[k])});
    traces.push_back(std::move(*r));
  }

  std::vector<TelemetryRun> telemetry;
  for (size_t k = 0; k < tunings.size(); ++k) telemetry.push_back({tunings[k], &traces[k], &physics[k]});
  if (!telemetry_path.empty()) {
    std::ofstream out(telemetry_path);
    write_telemetry_csv(out, telemetry, rate_hz);
    if (!out.flush()) {
      std::cerr << "error: --telemetry " << telemetry_path << ": cannot write\n";
      return kExitRun;
    }
  }
  if (!plot_path.empty()) {
    if (const auto plotted = plot_telemetry(plot_path, setup.manoeuvre.name, telemetry); auto* e = plotted.if_error()) {
      std::cerr << "error: --plot " << plot_path << ": " << e->message << "\n";
      return kExitRun;
    }
  }

  if (json) {
    std::cout << (runs.size() == 1 ? metrics_json(setup.manoeuvre.name, runs[0].metrics) : comparison_json(setup.manoeuvre.name, runs))
              << "\n";
  } else {
    std::cout << setup.manoeuvre.name << " on " << setup.track.description().name << " ("
              << (traces[0].samples.empty() ? 0.0 : traces[0].samples.back().t_s) << " s simulated)\n";
    print_metrics_table(std::cout, runs);
  }
  return 0;
}
