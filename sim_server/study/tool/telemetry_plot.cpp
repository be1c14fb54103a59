#include "sim_server/study/tool/telemetry_plot.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

namespace tunesim {
namespace {

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

}  // namespace

std::string plot_telemetry(const std::string& png_path, const std::string& title, const std::vector<TelemetryRun>& runs) {
  char dir_template[] = "/tmp/tunesim-plot-XXXXXX";
  if (!mkdtemp(dir_template)) return "cannot create a temporary directory for the plot data";
  const std::filesystem::path dir(dir_template);
  // One CSV per run at 200 Hz: plenty for the eye, small for gnuplot.
  for (size_t k = 0; k < runs.size(); ++k) {
    std::ofstream f(dir / ("run" + std::to_string(k) + ".csv"));
    write_telemetry_csv(f, {runs[k]}, 200);
  }
  // Columns (report.hpp): 2 t, 3 speed, then per wheel w (0..3) compression 8 + 5 w, normal force 10 + 5 w.
  std::ostringstream g;
  g << "set terminal pngcairo size 1200,1000 noenhanced font 'sans,9'\n"
    << "set output " << quoted(png_path) << "\n"
    << "set datafile separator ','\nset key outside right top\nset grid\n"
    << "set multiplot layout 3,1 title " << quoted(title) << "\n";
  static const char* wheels[4] = {"fl", "fr", "rl", "rr"};
  auto panel = [&](const char* ylabel, const std::string& column_of_wheel, bool per_wheel) {
    g << "set ylabel " << quoted(ylabel) << "\nset xlabel 't (s)'\nplot ";
    bool first = true;
    for (size_t k = 0; k < runs.size(); ++k) {
      const std::string file = quoted((dir / ("run" + std::to_string(k) + ".csv")).string());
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
  const std::filesystem::path script = dir / "plot.gp";
  std::ofstream(script) << g.str();

  std::string error;
  const pid_t pid = fork();
  if (pid < 0) {
    error = "cannot start gnuplot (fork failed)";
  } else if (pid == 0) {
    execlp("gnuplot", "gnuplot", script.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  } else {
    int status = 0;
    waitpid(pid, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) == 127)
      error = "gnuplot is not installed (Debian package gnuplot-nox; scripts/deps.sh installs it)";
    else if (WEXITSTATUS(status) != 0)
      error = "gnuplot failed writing " + png_path + " (exit " + std::to_string(WEXITSTATUS(status)) + ")";
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  return error;
}

}  // namespace tunesim
