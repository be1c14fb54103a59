// The shared gnuplot runner (sim_server/plot): a real gnuplot writes a PNG from a script and a
// data file named by its bare name; every failure says what failed.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "sim_server/plot/gnuplot_runner.hpp"

namespace tunesim::plot {
namespace {

std::string temp_png(const char* tag) { return "/tmp/tunesim_plot_test_" + std::to_string(::getpid()) + tag + ".png"; }

TEST(GnuplotRunner, WritesAPngFromADataFileNamedByItsBareName) {
  const std::string png = temp_png("ok");
  std::remove(png.c_str());
  GnuplotJob job;
  job.width_px = 320;
  job.height_px = 200;
  job.data_files.emplace_back("line.dat", "0 0\n1 1\n2 4\n");
  job.script = "plot 'line.dat' using 1:2 with lines title " + quoted("it's a line");
  ASSERT_EQ(run_gnuplot(job, png), "");
  std::ifstream f(png, std::ios::binary);
  unsigned char header[24] = {};
  f.read(reinterpret_cast<char*>(header), sizeof header);
  EXPECT_EQ(std::string(reinterpret_cast<char*>(header) + 1, 3), "PNG");
  // IHDR width and height, big-endian at bytes 16 and 20.
  EXPECT_EQ((header[18] << 8) | header[19], 320);
  EXPECT_EQ((header[22] << 8) | header[23], 200);
  std::remove(png.c_str());
}

TEST(GnuplotRunner, QuotedDoublesSingleQuotes) { EXPECT_EQ(quoted("it's"), "'it''s'"); }

TEST(GnuplotRunner, FailuresNameWhatFailed) {
  GnuplotJob job;
  job.script = "plot x";
  EXPECT_EQ(run_gnuplot(job, "/nonexistent-dir-tunesim/x.png"),
            "cannot write /nonexistent-dir-tunesim/x.png: No such file or directory");
  job.width_px = 8;
  EXPECT_NE(run_gnuplot(job, temp_png("size")).find("width and height must be in [16, 10000]"), std::string::npos);
  job.width_px = 100;
  job.data_files.emplace_back("../escape.dat", "1 1\n");
  EXPECT_EQ(run_gnuplot(job, temp_png("name")), "plot data file name '../escape.dat' is not a bare file name");
  job.data_files.clear();
  const std::string png = temp_png("bad");
  job.script = "plot 'no_such_file.dat' using 1:2";
  const std::string e = run_gnuplot(job, png);
  EXPECT_NE(e.find("gnuplot failed"), std::string::npos) << e;
  EXPECT_NE(e.find("no_such_file.dat"), std::string::npos) << e;
  EXPECT_FALSE(std::ifstream(png).good()) << "a failed plot leaves no empty file behind";
}

}  // namespace
}  // namespace tunesim::plot
