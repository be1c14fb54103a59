#pragma once
// Runs gnuplot (a subprocess, Debian package gnuplot-nox) on a script and the data files it reads,
// writing one PNG (pngcairo). The files live in a fresh temporary directory that gnuplot runs
// in, so a script names them by their bare names; the directory is removed afterwards.
#include <string>
#include <utility>
#include <vector>

#include "sim_server/util/result.hpp"

namespace tunesim::plot {

struct GnuplotJob {
  int width_px = 1200;   // [16, 10000]
  int height_px = 900;   // [16, 10000]
  std::string script;    // gnuplot commands after the terminal and output lines
  std::vector<std::pair<std::string, std::string>> data_files;  // bare file name, contents
};

// A gnuplot single-quoted string literal ('' inside).
std::string quoted(const std::string& s);

// Writes png_path (relative to the caller's working directory, or absolute). The Error says what
// failed: the output cannot be written (naming the path and why), gnuplot missing, gnuplot's
// error message.
Result<void> run_gnuplot(const GnuplotJob& job, const std::string& png_path);

}  // namespace tunesim::plot
