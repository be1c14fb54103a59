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
  ASSERT_EQ(run_gnuplot(job, png).message(), "");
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
  const auto unwritable = run_gnuplot(job, "/nonexistent-dir-tunesim/x.png");
  ASSERT_FALSE(unwritable);
  EXPECT_EQ(unwritable.error().message, "cannot write /nonexistent-dir-tunesim/x.png: No such file or directory");
  EXPECT_EQ(unwritable.error().field, "output");
  EXPECT_EQ(unwritable.error().value, "/nonexistent-dir-tunesim/x.png");
  job.width_px = 8;
  const auto small = run_gnuplot(job, temp_png("size"));
  ASSERT_FALSE(small);
  EXPECT_NE(small.error().message.find("width and height must be in [16, 10000]"), std::string::npos);
  EXPECT_EQ(small.error().value, "8x900");
  EXPECT_EQ(small.error().range, "[16, 10000]x[16, 10000]");
  job.width_px = 100;
  job.data_files.emplace_back("../escape.dat", "1 1\n");
  const auto escape = run_gnuplot(job, temp_png("name"));
  ASSERT_FALSE(escape);
  EXPECT_EQ(escape.error().message, "plot data file name '../escape.dat' is not a bare file name");
  EXPECT_EQ(escape.error().value, "../escape.dat");
  job.data_files.clear();
  const std::string png = temp_png("bad");
  job.script = "plot 'no_such_file.dat' using 1:2";
  const std::string e = run_gnuplot(job, png).message();
  EXPECT_NE(e.find("gnuplot failed"), std::string::npos) << e;
  EXPECT_NE(e.find("no_such_file.dat"), std::string::npos) << e;
  EXPECT_FALSE(std::ifstream(png).good()) << "a failed plot leaves no empty file behind";
}

}  // namespace
}  // namespace tunesim::plot
