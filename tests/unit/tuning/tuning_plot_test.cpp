// tunesim-tune --plot: the step response of the linear quarter car against the second-order
// formulas, the mode points fed to gnuplot against the quarter car's characteristic polynomial
// worked from the default tuning by hand, and the real binary writing a PNG of the asked size.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "sim_server/render/png_codec.hpp"
#include "sim_server/tuning/solver.hpp"
#include "sim_server/tuning/step_response.hpp"
#include "sim_server/tuning/tool/tuning_plot.hpp"
#include "test_helpers.hpp"
#include "tests/support/child_process.hpp"

namespace tunesim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The defaults by hand (data/tunings/default.toml): M/4 = 1200 / 4 = 300 kg, m_w = 10 kg,
// rest length 0.4 / (1 - 0.2) = 0.5 m, static compression 0.5 - 0.3 = 0.2 m,
// k = 1200 * 9.81 / (4 * 0.2) = 14,715 N/m, c = 0.5 * 2 sqrt(14,715 * 300) = 2,101.07 N s/m,
// kt = 200,000 N/m, ct = 0.3 * 2 sqrt(200,000 * 10) = 848.53 N s/m;
// compressed: kc = 10 * 5^2 / 0.05^2 = 100,000 N/m, cc = 0.8 * 2 sqrt(100,000 * 300) = 8,763.56 N s/m,
// the sum c + cc = 10,864.63 clamped to m_eff / dt = (300 * 10 / 310) / 0.001 = 9,677.42 N s/m.
constexpr double kM = 300, kMw = 10, kK = 14715, kC = 2101.0711553871750, kKt = 200000, kCt = 848.52813742385706;
constexpr double kKc = 100000, kCc = 8763.5609200826570, kCClamped = 9677.4193548387097, kDt = 0.001;

QuarterCar default_quarter_car() { return {kM, kMw, kK, kC, kKt, kCt}; }

// det(s^2 Mass + s C + K) of the two-mass system, divided by its size at |s| so that 0 means a root:
// (M s^2 + c s + k)(m s^2 + (c + ct) s + k + kt) - (c s + k)^2.
double characteristic_residual(std::complex<double> s, double k, double c) {
  const std::complex<double> body = kM * s * s + c * s + k, wheel = kMw * s * s + (c + kCt) * s + k + kKt;
  const std::complex<double> coupling = c * s + k;
  const double scale = std::abs(body) * std::abs(wheel) + std::abs(coupling) * std::abs(coupling);
  return std::abs(body * wheel - coupling * coupling) / scale;
}

struct ModePoint {
  double re = 0, im = 0, amplification = 0;
  std::string label;
};

// Blocks of modes.dat separated by two blank lines (gnuplot's index), '#' lines skipped.
std::vector<std::vector<ModePoint>> parse_modes(const std::string& text) {
  std::vector<std::vector<ModePoint>> blocks(1);
  std::istringstream in(text);
  int blank = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) {
      if (++blank == 2 && !blocks.back().empty()) blocks.emplace_back();
      continue;
    }
    blank = 0;
    if (line[0] == '#') continue;
    ModePoint p;
    std::istringstream f(line);
    f >> p.re >> p.im >> p.amplification >> p.label;
    blocks.back().push_back(p);
  }
  if (blocks.back().empty()) blocks.pop_back();
  return blocks;
}

std::string data_file(const plot::GnuplotJob& job, const std::string& name) {
  for (const auto& [n, contents] : job.data_files)
    if (n == name) return contents;
  return "";
}

TEST(StepResponse, BodyOvershootAndSettleMatchTheSecondOrderFormulas) {
  const StepResponse r = quarter_car_step_response(default_quarter_car(), 9.81, kDt, 4.0);
  // Static solution: wheel -(300 + 10) 9.81 / 200,000 = -15.21 mm, body 300 * 9.81 / 14,715 = 200 mm below it.
  EXPECT_NEAR(r.wheel_final_m, -0.0152055, 1e-6);
  EXPECT_NEAR(r.body_final_m, -0.2152055, 1e-6);
  EXPECT_NEAR(r.body_m.back(), r.body_final_m, 0.002 * std::abs(r.body_final_m)) << "not settled after 4 s";
  EXPECT_NEAR(r.wheel_m.back(), r.wheel_final_m, 0.01 * std::abs(r.wheel_final_m));
  // The slow pair of the quarter car's characteristic polynomial (roots found by hand, Durand-Kerner):
  // lambda dt = -0.003220 +- 0.006187 i, so zeta = 0.003220 / 0.006975 = 0.4617 and
  // omega_n = 6.975 rad/s; a second-order step then overshoots by exp(-zeta pi / sqrt(1 - zeta^2)) = 19.5 %.
  const double zeta = 0.003220 / std::hypot(0.003220, 0.006187), omega_n = std::hypot(0.003220, 0.006187) / kDt;
  const double overshoot = std::exp(-zeta * kPi / std::sqrt(1 - zeta * zeta));
  EXPECT_NEAR(overshoot, 0.195, 0.001);
  // The wheel hop (~150 /s, critically damped) barely shapes the body: within 1.5 percentage points.
  EXPECT_NEAR(r.body_overshoot, overshoot, 0.015) << r.body_overshoot;
  // Peak at half the damped period pi / (omega_n sqrt(1 - zeta^2)) = 0.508 s.
  const double omega_d = omega_n * std::sqrt(1 - zeta * zeta);
  EXPECT_NEAR(r.body_peak_time_s, kPi / omega_d, 0.03);
  // 2 % settling: the envelope exp(-zeta omega_n t) / sqrt(1 - zeta^2) falls to 0.02 at
  // t = -ln(0.02 sqrt(1 - zeta^2)) / (zeta omega_n) = 1.25 s; the response itself leaves the band
  // for the last time within half a damped period before that.
  const double envelope_s = -std::log(0.02 * std::sqrt(1 - zeta * zeta)) / (zeta * omega_n);
  EXPECT_LE(r.body_settle_time_s, envelope_s + 0.02);
  EXPECT_GE(r.body_settle_time_s, envelope_s - kPi / omega_d);
}

TEST(StepResponse, NoDampingNeverSettles) {
  QuarterCar q = default_quarter_car();
  q.damper_n_s_per_m = 0;
  q.tyre_damper_n_s_per_m = 0;
  const StepResponse r = quarter_car_step_response(q, 9.81, kDt, 3.0);
  EXPECT_EQ(r.body_settle_time_s, -1);
  // Undamped: the body swings to about twice its static deflection (overshoot ~100 %).
  EXPECT_GT(r.body_overshoot, 0.9);
  EXPECT_LE(r.time_s.size(), 2000u);
}

TEST(TuningPlot, ModePointsAreTheRootsOfTheQuarterCarAtTheDefaults) {
  const SolveResult solved = solve(default_designer_params(), kDt);
  ASSERT_TRUE(solved.ok);
  const plot::GnuplotJob job = tuning_plot_job("default", solved, 9.81, 800, 600);
  const auto blocks = parse_modes(data_file(job, "modes.dat"));
  ASSERT_EQ(blocks.size(), 5u) << data_file(job, "modes.dat");
  // Normal regime (requested = effective, no clamp binds): the slow complex pair and two real
  // wheel roots -0.106889 and -0.188634 (critically damped wheel hop, (c + ct) / (2 m_w) dt = 0.147).
  // Compressed: k + kc = 114,715 N/m with c + cc = 10,864.63 requested (-0.006923 + 0.019431 i,
  // -0.015253, -1.178433) and 9,677.42 effective (-0.006678 + 0.018434 i, -0.018901, -1.052595).
  struct Expect {
    size_t block;
    double k, c;
    std::vector<std::complex<double>> z;
  };
  const Expect expect[] = {
      {0, kK, kC, {{-0.003220, 0.006187}, {-0.106889, 0}, {-0.188634, 0}}},
      {1, kK, kC, {{-0.003220, 0.006187}, {-0.106889, 0}, {-0.188634, 0}}},
      {2, kK + kKc, kC + kCc, {{-0.015253, 0}, {-0.006923, 0.019431}, {-1.178433, 0}}},
      {3, kK + kKc, kCClamped, {{-0.018901, 0}, {-0.006678, 0.018434}, {-1.052595, 0}}},
  };
  for (const auto& e : expect) {
    const auto& points = blocks[e.block];
    ASSERT_EQ(points.size(), e.z.size()) << "block " << e.block;
    for (const auto& want : e.z) {
      bool found = false;
      for (const auto& p : points) {
        if (std::abs(std::complex<double>(p.re, p.im) - want) > 2e-6) continue;
        found = true;
        EXPECT_LT(characteristic_residual(std::complex<double>(p.re, p.im) / kDt, e.k, e.c), 1e-6);
        // |R(z)| of RK4, by hand from the polynomial.
        const std::complex<double> z(p.re, p.im);
        EXPECT_NEAR(p.amplification, std::abs(1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0), 1e-8);
        EXPECT_LT(p.amplification, 1.0);
      }
      EXPECT_TRUE(found) << "block " << e.block << ": no point at " << want.real() << "+" << want.imag() << "i\n"
                         << data_file(job, "modes.dat");
    }
  }
  EXPECT_EQ(blocks[1][0].label, "body");
  // The tread block holds every tread mode of the report.
  size_t tread_modes = 0;
  for (const auto& t : solved.stability.tread) tread_modes += t.modes.size();
  EXPECT_EQ(blocks[4].size(), tread_modes);
  // The script draws |R| = 1 from the RK4 polynomial and plots every block.
  EXPECT_NE(job.script.find("(x + y*{0,1})**4/24"), std::string::npos);
  EXPECT_NE(job.script.find("set cntrparam levels discrete 1"), std::string::npos);
  for (int i = 0; i < 5; ++i) EXPECT_NE(job.script.find("'modes.dat' index " + std::to_string(i)), std::string::npos);
  EXPECT_NE(job.script.find("overshoot"), std::string::npos);
  EXPECT_NE(job.script.find("settles"), std::string::npos);
}

struct ToolRun {
  int status = -1;
  std::string err;
};

// Runs tunesim-tune with args (words without spaces or quotes; no shell): exit status, stderr.
ToolRun run_tune(const std::string& args) {
  const test::ProcessResult p = test::run_process(test::split_words(std::string(TUNESIM_BIN_DIR) + "/tunesim-tune " + args), 120);
  ToolRun r;
  r.status = p.exit_code;
  r.err = p.err + p.error;
  return r;
}

TEST(TuningPlot, ToolWritesAPngOfTheAskedSizeThatIsNotBlank) {
  const std::string png = "/tmp/tunesim_tune_plot_test_" + std::to_string(::getpid()) + ".png";
  std::remove(png.c_str());
  const ToolRun r = run_tune(test::source_path("data/tunings/default.toml") + " --no-lap --plot " + png +
                             " --plot-size 900x700");
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream f(png, std::ios::binary);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const auto decoded = decode_png(bytes.data(), bytes.size());
  ASSERT_TRUE(decoded) << decoded.error().message;
  const DecodedImage& img = *decoded;
  EXPECT_EQ(img.width, 900);
  EXPECT_EQ(img.height, 700);
  // Not blank: the grey level varies (a white page has variance 0; lines, fills and text give far more).
  double sum = 0, sum2 = 0;
  const size_t n = static_cast<size_t>(img.width) * img.height;
  for (size_t i = 0; i < n; ++i) {
    const double grey = (img.rgba[4 * i] + img.rgba[4 * i + 1] + img.rgba[4 * i + 2]) / 3.0;
    sum += grey;
    sum2 += grey * grey;
  }
  const double mean = sum / n;
  EXPECT_GT(sum2 / n - mean * mean, 100.0);
  // Several colours of the legend are present: the region fill and the body line (#1f77b4).
  size_t blue = 0;
  for (size_t i = 0; i < n; ++i)
    blue += img.rgba[4 * i] == 0x1f && img.rgba[4 * i + 1] == 0x77 && img.rgba[4 * i + 2] == 0xb4;
  EXPECT_GT(blue, 500u);
  std::remove(png.c_str());
}

TEST(TuningPlot, BadPathOrSizeIsAClearError) {
  const ToolRun r = run_tune(test::source_path("data/tunings/default.toml") +
                             " --no-lap --plot /nonexistent-dir-tunesim/x.png");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("--plot: cannot write /nonexistent-dir-tunesim/x.png: No such file or directory"),
            std::string::npos)
      << r.err;
  const ToolRun size = run_tune(test::source_path("data/tunings/default.toml") + " --no-lap --plot /tmp/x.png --plot-size 5x5");
  EXPECT_EQ(size.status, 1);
  EXPECT_NE(size.err.find("width and height must be in [16, 10000]"), std::string::npos) << size.err;
  const ToolRun junk = run_tune(test::source_path("data/tunings/default.toml") + " --no-lap --plot /tmp/x.png --plot-size big");
  EXPECT_EQ(junk.status, 1);
  EXPECT_NE(junk.err.find("--plot-size = 'big' is not WIDTHxHEIGHT"), std::string::npos) << junk.err;
}

}  // namespace
}  // namespace tunesim
