// tunesim-eval as a user runs it: JSON metrics, two tunings side by side with their
// differences, telemetry CSV at the asked rate, a PNG overlay, and errors that name the field.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/child_process.hpp"

namespace {

struct EvalRun {
  int status = -1;
  std::string out;
};

// Runs tunesim-eval (no shell) in the source tree with args split at spaces (options and paths
// without spaces); stdout and stderr together.
EvalRun eval(const std::string& args) {
  std::vector<std::string> argv = {std::string(TUNESIM_BIN_DIR) + "/tunesim-eval"};
  std::istringstream words(args);
  for (std::string w; words >> w;) argv.push_back(w);
  tunesim::test::RunOptions o;
  o.cwd = TUNESIM_SOURCE_DIR;
  o.merge_stderr = true;
  const tunesim::test::ProcessResult p = tunesim::test::run_process(argv, o);
  return {p.exit_code, p.out + p.error};
}

TEST(EvalTool, TwoTuningsSideBySideWithDifferences) {
  const EvalRun r = eval("settle --tuning data/tunings/default.toml --tuning data/tunings/stiff.toml --json");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["runs"].size(), 2u);
  const double a = j["runs"][0]["metrics"]["overshoot_fraction"], b = j["runs"][1]["metrics"]["overshoot_fraction"];
  EXPECT_NE(a, b);
  EXPECT_EQ(j["differences"][0]["metrics"]["overshoot_fraction"].get<double>(), b - a);
  EXPECT_EQ(j["differences"][0]["tuning"], "data/tunings/stiff.toml");
  const EvalRun table = eval("settle --tuning data/tunings/default.toml --tuning data/tunings/stiff.toml");
  EXPECT_NE(table.out.find("diff 2-1"), std::string::npos) << table.out;
}

TEST(EvalTool, RepeatedRunsPrintTheSameBytes) {
  const EvalRun a = eval("bump --json"), b = eval("bump --json");
  ASSERT_EQ(a.status, 0) << a.out;
  EXPECT_EQ(a.out, b.out);
}

TEST(EvalTool, SetChangesTheTuningAndBadValuesNameTheField) {
  const EvalRun base = eval("settle --json"), soft = eval("settle --json --set suspension.damping_factor=0.3");
  ASSERT_EQ(soft.status, 0) << soft.out;
  EXPECT_NE(base.out, soft.out);
  const EvalRun bad = eval("settle --set suspension.damping_factor=7");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.out.find("suspension.damping_factor = 7"), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("[0, 1]"), std::string::npos) << bad.out;
  const EvalRun missing = eval("no_such_manoeuvre");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.out.find("known: banked_hairpin"), std::string::npos) << missing.out;
}

// 5 s of settle at 20 Hz: samples at 0.001 (the first tick), 0.05, 0.10, ... 5.0 s -> 101 rows.
TEST(EvalTool, TelemetryCsvAtTheAskedRateAndAPngOverlay) {
  const std::string csv = "/tmp/tunesim-eval-test.csv", png = "/tmp/tunesim-eval-test.png";
  std::remove(csv.c_str());
  std::remove(png.c_str());
  const EvalRun r = eval("settle --tuning data/tunings/default.toml --tuning data/tunings/soft.toml --telemetry " + csv +
                     " --rate 20 --plot " + png);
  ASSERT_EQ(r.status, 0) << r.out;
  std::ifstream f(csv);
  std::string header, line;
  std::getline(f, header);
  EXPECT_EQ(header.rfind("run,t_s,speed_m_per_s,height_m", 0), 0u) << header;
  EXPECT_NE(header.find("compression_rr_fraction"), std::string::npos);
  int rows = 0;
  while (std::getline(f, line)) ++rows;
  EXPECT_EQ(rows, 2 * 101);
  std::ifstream p(png, std::ios::binary);
  char sig[8] = {};
  p.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG") << "no PNG written (gnuplot-nox installed?)";
}

TEST(EvalTool, HelpNamesEveryOption) {
  const EvalRun r = eval("--help");
  EXPECT_EQ(r.status, 0);
  for (const char* o : {"--tuning", "--set", "--json", "--telemetry", "--rate", "--plot", "--list-metrics", "--manoeuvre-dir"})
    EXPECT_NE(r.out.find(o), std::string::npos) << o;
}

}  // namespace
