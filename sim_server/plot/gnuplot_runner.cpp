#include "sim_server/plot/gnuplot_runner.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <system_error>

namespace tunesim::plot {
namespace {

namespace fs = std::filesystem;

// The first lines gnuplot wrote on stderr, for the error message.
std::string first_lines(const fs::path& file, int lines) {
  std::ifstream in(file);
  std::string out, line;
  for (int i = 0; i < lines && std::getline(in, line); ++i) {
    if (line.empty()) continue;
    out += (out.empty() ? "" : " | ") + line;
  }
  return out;
}

// Runs gnuplot on script inside dir; its stderr goes to err_file. Empty on exit status 0.
std::string exec_gnuplot(const fs::path& dir, const fs::path& script, const fs::path& err_file) {
  const pid_t pid = fork();
  if (pid < 0) return "cannot start gnuplot (fork failed: " + std::string(std::strerror(errno)) + ")";
  if (pid == 0) {
    const int fd = ::open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    if (fd >= 0) dup2(fd, STDERR_FILENO);
    if (chdir(dir.c_str()) != 0) _exit(126);
    execlp("gnuplot", "gnuplot", script.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (!WIFEXITED(status)) return "gnuplot was killed (signal " + std::to_string(WTERMSIG(status)) + ")";
  if (WEXITSTATUS(status) == 127) return "gnuplot is not installed (Debian package gnuplot-nox; scripts/deps.sh installs it)";
  if (WEXITSTATUS(status) != 0) {
    const std::string why = first_lines(err_file, 6);
    return "gnuplot failed (exit " + std::to_string(WEXITSTATUS(status)) + ")" + (why.empty() ? "" : ": " + why);
  }
  return "";
}

}  // namespace

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

Result<void> run_gnuplot(const GnuplotJob& job, const std::string& png_path) {
  if (job.width_px < 16 || job.width_px > 10000 || job.height_px < 16 || job.height_px > 10000) {
    const std::string size = std::to_string(job.width_px) + "x" + std::to_string(job.height_px);
    return Error{"plot size " + size + " is out of range: width and height must be in [16, 10000] pixels", "plot size",
                 size, "[16, 10000]x[16, 10000]"};
  }
  if (png_path.empty()) return error("no output file given for the plot");
  std::error_code ec;
  const fs::path out = fs::absolute(png_path, ec);
  if (ec) return Error{"cannot write " + png_path + ": " + ec.message(), "output", png_path, ""};
  // Open it first, so that a missing directory or a denied write is reported as such.
  const bool existed = fs::exists(out, ec);
  if (FILE* f = std::fopen(out.c_str(), "ab")) {
    std::fclose(f);
  } else {
    return Error{"cannot write " + png_path + ": " + std::strerror(errno), "output", png_path, ""};
  }
  char dir_template[] = "/tmp/tunesim-plot-XXXXXX";
  if (!mkdtemp(dir_template)) return error("cannot create a temporary directory for the plot data");
  const fs::path dir(dir_template);
  std::optional<Error> failed;
  for (const auto& [name, contents] : job.data_files) {
    if (name.empty() || name.find('/') != std::string::npos || name == "plot.gp" || name == "gnuplot.err") {
      failed = Error{"plot data file name '" + name + "' is not a bare file name", "data file name", name,
                     "a bare file name (no '/'), not plot.gp or gnuplot.err"};
      break;
    }
    std::ofstream f(dir / name, std::ios::binary);
    f << contents;
    if (!f) {
      failed = error("cannot write the plot data file " + (dir / name).string());
      break;
    }
  }
  if (!failed) {
    std::ostringstream g;
    g << "set terminal pngcairo size " << job.width_px << "," << job.height_px << " noenhanced font 'sans,9'\n"
      << "set output " << quoted(out.string()) << "\n"
      << job.script << "\nunset output\n";
    std::ofstream(dir / "plot.gp") << g.str();
    if (std::string e = exec_gnuplot(dir, dir / "plot.gp", dir / "gnuplot.err"); !e.empty()) failed = error(e);
  }
  if (!failed && (fs::file_size(out, ec) == 0 || ec)) failed = error("gnuplot wrote nothing to " + png_path);
  if (failed && !existed) fs::remove(out, ec);
  fs::remove_all(dir, ec);
  if (failed) return *failed;
  return {};
}

}  // namespace tunesim::plot
