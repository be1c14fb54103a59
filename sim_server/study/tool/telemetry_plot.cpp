#include "sim_server/study/tool/telemetry_plot.hpp"

#include <sstream>

#include "sim_server/plot/gnuplot_runner.hpp"

namespace tunesim {

Result<void> plot_telemetry(const std::string& png_path, const std::string& title, const std::vector<TelemetryRun>& runs) {
  using plot::quoted;
  plot::GnuplotJob job;
  job.width_px = 1200;
  job.height_px = 1000;
  // One CSV per run at 200 Hz: plenty for the eye, small for gnuplot.
  for (size_t k = 0; k < runs.size(); ++k) {
    std::ostringstream f;
    write_telemetry_csv(f, {runs[k]}, 200);
    job.data_files.emplace_back("run" + std::to_string(k) + ".csv", f.str());
  }
  // Columns (report.hpp): 2 t, 3 speed, then per wheel w (0..3) compression 8 + 5 w, normal force 10 + 5 w.
  std::ostringstream g;
  g << "set datafile separator ','\nset key outside right top\nset grid\n"
    << "set multiplot layout 3,1 title " << quoted(title) << "\n";
  static const char* wheels[4] = {"fl", "fr", "rl", "rr"};
  auto panel = [&](const char* ylabel, const std::string& column_of_wheel, bool per_wheel) {
    g << "set ylabel " << quoted(ylabel) << "\nset xlabel 't (s)'\nplot ";
    bool first = true;
    for (size_t k = 0; k < runs.size(); ++k) {
      const std::string file = quoted("run" + std::to_string(k) + ".csv");
      for (int w = 0; w < (per_wheel ? 4 : 1); ++w) {
        const std::string col = per_wheel ? std::to_string(std::stoi(column_of_wheel) + 5 * w) : column_of_wheel;
        g << (first ? "" : ", ") << file << " every ::1 using 2:" << col << " with lines lc " << k + 1 << " dt " << w + 1
          << " title " << quoted(runs[k].label + (per_wheel ? std::string(" ") + wheels[w] : std::string()));
        first = false;
      }
    }
    g << "\n";
  };
  panel("suspension compression (fraction of travel)", "8", true);
  panel("forward speed (m/s)", "3", false);
  panel("normal force (N)", "10", true);
  g << "unset multiplot\n";
  job.script = g.str();
  return plot::run_gnuplot(job, png_path);
}

}  // namespace tunesim
