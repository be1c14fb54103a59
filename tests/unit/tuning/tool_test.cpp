// Runs the real tunesim-tune binary and checks its output: every formula is recomputed from the
// --json object alone (designer params in, derived params out), exit status, error messages.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "test_helpers.hpp"
#include "tests/support/child_process.hpp"

namespace tunesim {
namespace {

using nlohmann::json;

struct RunResult {
  int exit_status = -1;
  std::string out;
  std::string err;
};

// Runs tunesim-tune (no shell) with args split at spaces: the arguments below are options and
// paths without spaces.
RunResult run_tool(const std::string& args) {
  std::vector<std::string> argv = {std::string(TUNESIM_BIN_DIR) + "/tunesim-tune"};
  std::istringstream words(args);
  for (std::string w; words >> w;) argv.push_back(w);
  const test::ProcessResult p = test::run_process(argv);
  return {p.exit_code, p.out, p.err + p.error};
}

std::string tuning(const std::string& name) { return test::source_path("data/tunings/" + name + ".toml"); }

void expect_rel(double actual, double expected, const std::string& what) {
  EXPECT_NEAR(actual, expected, 1e-12 * std::max(1.0, std::abs(expected))) << what;
}

// Every derived number recomputed from the designer numbers in the same JSON object.
void check_formulas(const json& j) {
  const json& d = j.at("designer");
  const json& out = j.at("derived");
  const json& phys = j.at("physics");
  const double dt = j.at("tick_dt_s"), g = j.at("gravity_m_per_s2");
  const double M = d["body"]["car_mass_kg"], mw = d["body"]["wheel_mass_kg"];
  const json& s = d["suspension"];
  const double rest = s["max_length_m"].get<double>() / (1 - s["min_compression_ratio"].get<double>());
  const double k = M * g / (4 * (rest - s["grounded_length_m"].get<double>()));
  const double v = s["max_collision_speed_m_per_s"], pen = s["max_penetration_m"];
  const double kc = mw * v * v / (pen * pen);
  const double c = s["damping_factor"].get<double>() * 2 * std::sqrt(k * M / 4);
  const double cc = s["compressed_damping_factor"].get<double>() * 2 * std::sqrt(kc * M / 4);
  const double kt = d["tyre"]["contact_stiffness_n_per_m"], r = d["tyre"]["radius_m"];
  const double ct = d["tyre"]["contact_damping_factor"].get<double>() * 2 * std::sqrt(kt * mw);
  const double m_eff = (M / 4 * mw) / (M / 4 + mw);
  expect_rel(out["rest_length_m"], rest, "rest_length_m");
  expect_rel(out["elasticity_n_per_m"], k, "elasticity_n_per_m");
  expect_rel(out["compressed_elasticity_n_per_m"], kc, "compressed_elasticity_n_per_m");
  expect_rel(out["requested_damper_n_s_per_m"], c, "requested_damper_n_s_per_m");
  expect_rel(out["requested_compressed_damper_n_s_per_m"], cc, "requested_compressed_damper_n_s_per_m");
  expect_rel(out["requested_contact_damper_n_s_per_m"], ct, "requested_contact_damper_n_s_per_m");
  expect_rel(out["suspension_reduced_mass_kg"], m_eff, "suspension_reduced_mass_kg");
  expect_rel(out["damper_n_s_per_m"], std::min(c, m_eff / dt), "damper_n_s_per_m");
  expect_rel(out["compressed_damper_n_s_per_m"], std::min(cc, m_eff / dt), "compressed_damper_n_s_per_m");
  expect_rel(out["contact_damper_n_s_per_m"], std::min(ct, mw / dt), "contact_damper_n_s_per_m");
  expect_rel(out["spin_inertia_kg_m2"], 0.5 * mw * r * r, "spin_inertia_kg_m2");
  const double L = d["body"]["body_length_m"], W = d["body"]["body_width_m"], H = d["body"]["body_height_m"];
  expect_rel(out["inertia_kg_m2"][0], M / 12 * (W * W + H * H), "inertia x");
  expect_rel(out["inertia_kg_m2"][1], M / 12 * (L * L + H * H), "inertia y");
  expect_rel(out["inertia_kg_m2"][2], M / 12 * (L * L + W * W), "inertia z");
  expect_rel(out["mount_positions_m"][0][0], d["body"]["wheelbase_m"].get<double>() / 2, "mount x");
  expect_rel(out["mount_positions_m"][3][1], -d["body"]["track_width_m"].get<double>() / 2, "mount y");
  expect_rel(out["max_steer_angle_rad"], d["drivetrain"]["max_steer_angle_deg"].get<double>() * M_PI / 180, "steer");
  // The physics block is what the simulation gets: the effective values.
  expect_rel(phys["suspension.elasticity_n_per_m"], k, "physics elasticity");
  expect_rel(phys["suspension.damper_n_s_per_m"], out["damper_n_s_per_m"], "physics damper");
  expect_rel(phys["suspension.compressed_damper_n_s_per_m"], out["compressed_damper_n_s_per_m"], "physics cdamper");
  expect_rel(phys["tyre.contact_damper_n_s_per_m"], out["contact_damper_n_s_per_m"], "physics contact");
  expect_rel(phys["suspension.rest_length_m"], rest, "physics rest");
  expect_rel(phys["tick_dt_s"], dt, "physics dt");
  EXPECT_EQ(phys["drivetrain.gear_count"], d["drivetrain"]["gear_ratios"].size());
  // Damper clamps: binds exactly when requested exceeds m_eff / dt.
  for (const json& cl : j.at("damper_clamps")) {
    const double limit = cl["effective_mass_kg"].get<double>() / dt;
    expect_rel(cl["limit_n_s_per_m"], limit, "clamp limit");
    EXPECT_EQ(cl["binds"].get<bool>(), cl["requested_n_s_per_m"].get<double>() > limit);
    EXPECT_LE(cl["effective_n_s_per_m"].get<double>() * dt / cl["effective_mass_kg"].get<double>(), 1.0 + 1e-12);
  }
  const json& clamps = j.at("damper_clamps");
  ASSERT_EQ(clamps.size(), 4u);
  expect_rel(clamps[3]["requested_n_s_per_m"],
             out["damper_n_s_per_m"].get<double>() + out["compressed_damper_n_s_per_m"].get<double>(), "outside sum");
  // The analysed systems: normal k, c; compressed (outside the travel) k + kc, clamped c + cc.
  const json& qn = j["stability"]["effective"]["normal"]["quarter_car"];
  const json& qc = j["stability"]["effective"]["compressed"]["quarter_car"];
  expect_rel(qn["sprung_mass_kg"], M / 4, "sprung mass");
  expect_rel(qn["spring_n_per_m"], k, "normal spring");
  expect_rel(qn["damper_n_s_per_m"], out["damper_n_s_per_m"], "normal damper");
  expect_rel(qn["tyre_damper_n_s_per_m"], out["contact_damper_n_s_per_m"], "tyre damper");
  expect_rel(qc["spring_n_per_m"], k + kc, "compressed spring");
  expect_rel(qc["damper_n_s_per_m"], clamps[3]["effective_n_s_per_m"], "compressed damper");
  expect_rel(j["stability"]["requested"]["compressed"]["quarter_car"]["damper_n_s_per_m"], c + cc, "requested sum");
  // Stability: every mode's |R(lambda dt)| recomputed, and the verdicts follow from it.
  for (const char* set : {"requested", "effective"}) {
    bool set_stable = true;
    for (const char* regime : {"normal", "compressed"}) {
      const json& rr = j["stability"][set][regime];
      bool stable = true;
      for (const json& m : rr["modes"]) {
        const std::complex<double> z(m["lambda_dt_re"].get<double>(), m["lambda_dt_im"].get<double>());
        const double amp = std::abs(1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0);
        EXPECT_NEAR(m["rk4_amplification"].get<double>(), amp, 1e-12 * std::max(1.0, amp));
        EXPECT_EQ(m["stable"].get<bool>(), amp <= 1.0);
        EXPECT_NEAR(m["lambda_dt_re"].get<double>(), m["eigenvalue_re_per_s"].get<double>() * dt, 1e-12);
        stable = stable && amp <= 1.0;
      }
      EXPECT_EQ(rr["stable"].get<bool>(), stable) << set << " " << regime;
      for (const json& u : rr["naive_undamped_modes"]) {
        EXPECT_EQ(u["passes"].get<bool>(), u["dt_2pi_over_period"].get<double>() < 2.828427);
      }
      set_stable = set_stable && stable;
    }
    EXPECT_EQ(j["stability"][set]["stable"].get<bool>(), set_stable);
  }
  EXPECT_GT(out["ride_frequency_hz"].get<double>(), 0.3);
  EXPECT_LT(out["ride_frequency_hz"].get<double>(), 5.0);
}

// default.toml holds the parameter table's defaults; the numbers worked by hand from them (the
// working is in formulas_test.cpp, DefaultTuningMatchesHandWorkedValues): rest 0.4 / 0.8 = 0.5 m;
// k = 1200 * 9.81 / (4 * 0.2) = 14,715 N/m; kc = 10 * 5^2 / 0.05^2 = 100,000 N/m;
// c = 0.5 * 2 sqrt(14,715 * 300) = 2,101.0712 N s/m; cc = 1.6 sqrt(3e7) = 8,763.5609 N s/m;
// ct = 0.6 sqrt(2e6) = 848.5281 N s/m; m_eff = 3,000 / 310 = 9.6774 kg, m_eff / dt = 9,677.42 N s/m.
// Outside the travel both dampers act: 2,101.07 + 8,763.56 = 10,864.63 N s/m > 9,677.42, so that
// clamp binds; the compressed quarter car's spring is 14,715 + 100,000 = 114,715 N/m. Mounts at
// x = 2.6 / 2 = 1.3 m, y = -1.6 / 2 = -0.8 m on the rear right.
void expect_default_numbers(const json& j) {
  const json& out = j.at("derived");
  expect_rel(out["rest_length_m"], 0.5, "rest_length_m");
  expect_rel(out["elasticity_n_per_m"], 14715.0, "elasticity_n_per_m");
  expect_rel(out["compressed_elasticity_n_per_m"], 100000.0, "compressed_elasticity_n_per_m");
  expect_rel(out["requested_damper_n_s_per_m"], 2101.071155387175, "requested_damper_n_s_per_m");
  expect_rel(out["requested_compressed_damper_n_s_per_m"], 8763.560920082658, "requested_compressed_damper");
  expect_rel(out["requested_contact_damper_n_s_per_m"], 848.5281374238571, "requested_contact_damper");
  expect_rel(out["suspension_reduced_mass_kg"], 3000.0 / 310.0, "suspension_reduced_mass_kg");
  expect_rel(out["damper_n_s_per_m"], 2101.071155387175, "damper_n_s_per_m (no clamp)");
  expect_rel(out["mount_positions_m"][0][0], 1.3, "mount x");
  expect_rel(out["mount_positions_m"][3][1], -0.8, "mount y");
  const json& clamps = j.at("damper_clamps");
  ASSERT_EQ(clamps.size(), 4u);
  expect_rel(clamps[3]["requested_n_s_per_m"], 2101.071155387175 + 8763.560920082658, "outside sum");
  EXPECT_TRUE(clamps[3]["binds"].get<bool>());
  expect_rel(clamps[3]["effective_n_s_per_m"], 3000.0 / 310.0 / 0.001, "outside clamped");
  expect_rel(j["stability"]["effective"]["compressed"]["quarter_car"]["spring_n_per_m"], 114715.0, "compressed spring");
}

TEST(TunesimTuneTool, JsonOfShippedTuningsSatisfiesEveryFormula) {
  for (const char* name : {"default", "soft", "stiff", "light_wheels"}) {
    const RunResult r = run_tool("--json " + tuning(name));
    ASSERT_EQ(r.exit_status, 0) << name << ": " << r.err;
    const json j = json::parse(r.out);
    EXPECT_TRUE(j["ok"].get<bool>());
    EXPECT_FALSE(j["forced"].get<bool>());
    EXPECT_TRUE(j["errors"].empty());
    SCOPED_TRACE(name);
    check_formulas(j);
    if (std::string(name) == "default") expect_default_numbers(j);
  }
}

TEST(TunesimTuneTool, DesignerParamsAreReportedWithDefaultsFilledIn) {
  const RunResult r = run_tool("--json " + tuning("soft"));
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["designer"]["suspension"]["grounded_length_m"].get<double>(), 0.2);  // from the file
  EXPECT_EQ(j["designer"]["body"]["car_mass_kg"].get<double>(), 1200.0);           // default
  EXPECT_EQ(j["designer"]["drivetrain"]["torque_curve_nm"].size(), 7u);
}

TEST(TunesimTuneTool, LightWheelsReportTheBindingClamp) {
  const RunResult r = run_tool("--json " + tuning("light_wheels"));
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_TRUE(j["damper_clamps"][0]["binds"].get<bool>());
  EXPECT_GT(j["damper_clamps"][0]["requested_n_s_per_m"].get<double>(), j["derived"]["damper_n_s_per_m"].get<double>());
  ASSERT_FALSE(j["binding_limits"].empty());
  const RunResult human = run_tool(tuning("light_wheels"));
  EXPECT_EQ(human.exit_status, 0);
  EXPECT_NE(human.out.find("BINDS"), std::string::npos) << human.out;
  EXPECT_NE(human.out.find("rest_length_m"), std::string::npos);
  EXPECT_NE(human.out.find("ride (body mode): frequency"), std::string::npos);
}

TEST(TunesimTuneTool, OtherTickDtChangesTheClamps) {
  const RunResult r = run_tool("--json --dt 0.002 " + tuning("light_wheels"));
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["tick_dt_s"].get<double>(), 0.002);
  check_formulas(j);
}

TEST(TunesimTuneTool, UnstableTuningIsRefusedUnlessForced) {
  const RunResult r = run_tool("--json " + tuning("unstable_example"));
  EXPECT_EQ(r.exit_status, 2);
  const json j = json::parse(r.out);
  EXPECT_FALSE(j["ok"].get<bool>());
  EXPECT_FALSE(j["stability"]["effective"]["stable"].get<bool>());
  ASSERT_FALSE(j["errors"].empty());
  EXPECT_EQ(j["errors"][0]["parameter"], "stability.effective.compressed.wheel");
  EXPECT_NE(r.err.find("unstable"), std::string::npos) << r.err;
  check_formulas(j);

  const RunResult forced = run_tool("--json --force " + tuning("unstable_example"));
  EXPECT_EQ(forced.exit_status, 0);
  const json f = json::parse(forced.out);
  EXPECT_TRUE(f["ok"].get<bool>());
  EXPECT_TRUE(f["forced"].get<bool>());

  const RunResult fine = run_tool("--dt 0.0001 " + tuning("unstable_example"));
  EXPECT_EQ(fine.exit_status, 0) << fine.err;
  EXPECT_NE(fine.out.find("verdict: stable"), std::string::npos);
}

TEST(TunesimTuneTool, InvalidInputExitsOneWithTheMessage) {
  const std::string path = "/tmp/tunesim_tune_bad_" + std::to_string(::getpid()) + ".toml";
  {
    std::ofstream f(path);
    f << "[suspension]\ndamping_factor = 1.4\n";
  }
  const RunResult r = run_tool(path);
  EXPECT_EQ(r.exit_status, 1);
  EXPECT_NE(r.err.find(path + ":2: suspension.damping_factor = 1.4 is not allowed: must be in [0, 1]"),
            std::string::npos)
      << r.err;
  const RunResult j = run_tool("--json " + path);
  EXPECT_EQ(j.exit_status, 1);
  EXPECT_FALSE(json::parse(j.out)["ok"].get<bool>());
  {
    std::ofstream f(path);
    f << "[suspension]\nspring_rate = 3\n";
  }
  const RunResult unknown = run_tool(path);
  EXPECT_EQ(unknown.exit_status, 1);
  EXPECT_NE(unknown.err.find("unknown key 'suspension.spring_rate'"), std::string::npos) << unknown.err;
  std::remove(path.c_str());

  const RunResult missing = run_tool("/nonexistent.toml");
  EXPECT_EQ(missing.exit_status, 1);
  EXPECT_NE(missing.err.find("/nonexistent.toml: cannot open tuning file"), std::string::npos);

  const RunResult bad_dt = run_tool("--dt 0 " + tuning("default"));
  EXPECT_EQ(bad_dt.exit_status, 1);
  EXPECT_NE(bad_dt.err.find("tick_dt_s = 0 is not allowed: must be in (0, 0.05] s"), std::string::npos) << bad_dt.err;

  const RunResult bad_set = run_tool("--set body.car_mass_kg=10 " + tuning("default"));
  EXPECT_EQ(bad_set.exit_status, 1);
  EXPECT_NE(bad_set.err.find("body.car_mass_kg = 10 is not allowed: must be in [300, 5000] kg"), std::string::npos);
}

TEST(TunesimTuneTool, SetOverridesAndPrintTomlRoundTrips) {
  const RunResult r = run_tool("--json --set suspension.damping_factor=0.9 " + tuning("default"));
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["designer"]["suspension"]["damping_factor"].get<double>(), 0.9);
  // Each --set takes exactly one assignment, so FILE may follow it.
  const RunResult two = run_tool("--set suspension.damping_factor=0.8 --set body.car_mass_kg=1300 " + tuning("default") +
                                 " --json");
  ASSERT_EQ(two.exit_status, 0) << two.err;
  const json t = json::parse(two.out);
  EXPECT_EQ(t["designer"]["suspension"]["damping_factor"].get<double>(), 0.8);
  EXPECT_EQ(t["designer"]["body"]["car_mass_kg"].get<double>(), 1300.0);
  check_formulas(t);
  const RunResult toml = run_tool("--print-toml " + tuning("default"));
  ASSERT_EQ(toml.exit_status, 0);
  std::ifstream f(tuning("default"));
  std::stringstream ss;
  ss << f.rdbuf();
  EXPECT_EQ(toml.out, ss.str());  // default.toml is the writer's output for the defaults
}

std::string gym() { return test::source_path("data/tracks/gym.toml"); }

bool has(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

// 5 kg wheels, travel 0.05-0.25 m, sitting at 0.12 m (the rest at the defaults). By hand: tyre
// deflection 305 * 9.81 / 200000 = 0.01496025 m, centre of mass 0.35 - 0.01496025 + 0.12 - 0.15 =
// 0.30503975 m, body underside 0.30503975 - 0.35 = -0.04496025 m: 4.5 cm inside the road.
const std::string kLowCar =
    "--set body.wheel_mass_kg=5 --set suspension.min_length_m=0.05 --set suspension.max_length_m=0.25 "
    "--set suspension.grounded_length_m=0.12 ";

TEST(TunesimTuneTool, BodyBelowTheRoadIsRefusedWithTheParametersNamed) {
  const RunResult r = run_tool(kLowCar + "--no-lap " + tuning("default"));
  EXPECT_EQ(r.exit_status, 3) << r.err;
  for (const char* p : {"suspension.grounded_length_m", "body.mount_height_above_com_m", "body.body_height_m",
                        "tyre.radius_m"}) {
    EXPECT_TRUE(has(r.err, p)) << p << " in: " << r.err;
  }
  EXPECT_TRUE(has(r.err, "0.04496")) << r.err;
  EXPECT_TRUE(has(r.err, "raise suspension.grounded_length_m by more than 0.04496")) << r.err;
  EXPECT_TRUE(has(r.out, "verdict: BODY IN THE ROAD (refused; --force to accept)")) << r.out;

  const RunResult forced = run_tool(kLowCar + "--no-lap --force " + tuning("default"));
  EXPECT_EQ(forced.exit_status, 0) << forced.err;
  EXPECT_TRUE(has(forced.err, "warning: accepted with --force although the body sits 0.04496")) << forced.err;
  EXPECT_TRUE(has(forced.out, "verdict: BODY IN THE ROAD (accepted with --force)")) << forced.out;

  const RunResult j = run_tool(kLowCar + "--no-lap --json " + tuning("default"));
  EXPECT_EQ(j.exit_status, 3);
  const json o = json::parse(j.out);
  EXPECT_FALSE(o["ok"].get<bool>());
  EXPECT_EQ(o["errors"][0]["parameter"], "body.ground_clearance_at_rest_m");
  EXPECT_NEAR(o["clearance"]["underside_idle_m"].get<double>(), -0.04496025, 1e-12);
  EXPECT_TRUE(o["clearance"]["touches_at_rest"].get<bool>());
}

TEST(TunesimTuneTool, FullCompressionClearanceIsReportedAndWarned) {
  // Default: at min_length 0.15 m the underside is 0.35 - 0.0152055 + 0.15 - 0.15 - 0.35 = -0.0152055 m.
  const RunResult j = run_tool("--json --no-lap " + tuning("default"));
  ASSERT_EQ(j.exit_status, 0) << j.err;
  const json o = json::parse(j.out);
  EXPECT_NEAR(o["clearance"]["underside_idle_m"].get<double>(), 0.1347945, 1e-12);
  EXPECT_NEAR(o["clearance"]["underside_full_compression_m"].get<double>(), -0.0152055, 1e-12);
  EXPECT_TRUE(o["clearance"]["scrapes_at_full_compression"].get<bool>());
  const RunResult h = run_tool("--no-lap " + tuning("default"));
  EXPECT_TRUE(has(h.out, "body underside -0.01521 m  SCRAPES")) << h.out;
  EXPECT_TRUE(has(h.out, "warning: the body reaches the road at suspension length 0.1652 m, before the bump stop at 0.15 m"))
      << h.out;
  EXPECT_TRUE(has(h.out, "body.ground_clearance_full_compression_m: at full compression the body underside is 0.0152055 m "
                         "below the road"))
      << h.out;
  // 2 cm more bump stop clears it: no warning.
  const RunResult clear = run_tool("--no-lap --set suspension.min_length_m=0.17 " + tuning("default"));
  EXPECT_FALSE(has(clear.out, "SCRAPES")) << clear.out;
}

TEST(TunesimTuneTool, DampingRatioOfEveryModeIsPrinted) {
  // By hand for the default tuning (advice_test.cpp has the working): ride 0.5, wheel hop
  // 2949.5993 / (2 sqrt(214715 * 10)) = 1.006472, body on the stop 0.926007 requested / 0.824819
  // clamped, wheel against the stop 10864.632 / (2 sqrt(114715 * 10)) = 5.071950 requested,
  // 9677.419 / 2142.1018 = 4.517722 clamped; the compressed pair alone on the wheel
  // 8763.5609 / (2 sqrt(100000 * 10)) = 4.381780.
  const RunResult j = run_tool("--json --no-lap " + tuning("default"));
  ASSERT_EQ(j.exit_status, 0) << j.err;
  const json m = json::parse(j.out)["mode_damping"];
  EXPECT_NEAR(m["ride"]["effective_damping_ratio"].get<double>(), 0.5, 1e-9);
  EXPECT_NEAR(m["wheel_hop"]["effective_damping_ratio"].get<double>(), 1.006472, 1e-5);
  EXPECT_NEAR(m["body_on_stop"]["effective_damping_ratio"].get<double>(), 0.824819, 1e-5);
  EXPECT_NEAR(m["wheel_against_stop"]["requested_damping_ratio"].get<double>(), 5.071950, 1e-5);
  EXPECT_NEAR(m["wheel_against_stop"]["effective_damping_ratio"].get<double>(), 4.517722, 1e-5);
  EXPECT_NEAR(json::parse(j.out)["compressed_pair_wheel_damping_ratio"].get<double>(), 4.381780, 1e-5);
  const RunResult h = run_tool("--no-lap " + tuning("default"));
  EXPECT_TRUE(has(h.out, "zeta 0.500 (requested 0.500)")) << h.out;
  EXPECT_TRUE(has(h.out, "zeta 4.518 (requested 5.072)")) << h.out;
  EXPECT_TRUE(has(h.out, "f sqrt(M / (4 m_w)) = 4.382")) << h.out;
}

// 5 kg wheels and the low travel again, with the mounts at the centre of mass so the body clears
// the road (underside 0.30503975 + 0.15 - 0.35 = 0.105 m at rest, 0.035 m at full compression).
// By hand (advice_test.cpp): damper + compressed damper 8338.38 N s/m against the limit
// m_eff / dt = 4918.03 N s/m; the compressed damping factor stops mattering above
// f0 = (4918.0328 - 2141.6100) / (2 sqrt(50000 * 300)) = 0.358435.
const std::string kFiveKgWheels = kLowCar + "--set body.mount_height_above_com_m=0 ";

TEST(TunesimTuneTool, BindingLimitAdviceNamesParameterDirectionAndLapCount) {
  const RunResult r = run_tool(kFiveKgWheels + "--json --lap --track " + gym() + " " + tuning("default"));
  ASSERT_EQ(r.exit_status, 0) << r.err;
  const json o = json::parse(r.out);
  const json& lap = o["lap"];
  ASSERT_TRUE(lap["completed"].get<bool>());
  const uint64_t hits = lap["damper_clamp_ticks"], ticks = lap["ticks"];
  EXPECT_GT(hits, 0u);
  EXPECT_EQ(hits, lap["outside_travel_ticks"].get<uint64_t>()) << "the sum binds exactly while a wheel is outside its travel";
  const json* advice = nullptr;
  for (const json& a : o["advice"])
    if (a["limit"] == "suspension.outside_travel_damper_n_s_per_m") advice = &a;
  ASSERT_NE(advice, nullptr) << o["advice"].dump(2);
  const std::string how = (*advice)["how_often"];
  EXPECT_TRUE(has(how, std::to_string(hits) + " of " + std::to_string(ticks) + " ticks")) << how;
  EXPECT_TRUE(has((*advice)["summary"].get<std::string>(), "8338.38 N s/m clamped to 4918.03 N s/m (59 %)"))
      << (*advice)["summary"];
  const std::string first = (*advice)["changes"][0];
  EXPECT_TRUE(has(first, "lower suspension.compressed_damping_factor below 0.358435")) << first;

  // The advice is true: any factor above 0.358435 drives the identical lap, one below it frees
  // the clamp.
  const RunResult half = run_tool(kFiveKgWheels + "--set suspension.compressed_damping_factor=0.5 --json --lap --track " +
                                  gym() + " " + tuning("default"));
  ASSERT_EQ(half.exit_status, 0) << half.err;
  EXPECT_EQ(json::parse(half.out)["lap"], lap) << "0.8 and 0.5 are both above the threshold";
  const RunResult below = run_tool(kFiveKgWheels + "--set suspension.compressed_damping_factor=0.3 --json --lap --track " +
                                   gym() + " " + tuning("default"));
  ASSERT_EQ(below.exit_status, 0) << below.err;
  EXPECT_EQ(json::parse(below.out)["lap"]["damper_clamp_ticks"].get<uint64_t>(), 0u);

  const RunResult human = run_tool(kFiveKgWheels + "--lap --track " + gym() + " " + tuning("default"));
  EXPECT_TRUE(has(human.out, "change: lower suspension.compressed_damping_factor below 0.358435")) << human.out;
  EXPECT_TRUE(has(human.out, "standard lap (")) << human.out;
}

TEST(TunesimTuneTool, HelpListsTheParameterTable) {
  const RunResult r = run_tool("--help");
  EXPECT_EQ(r.exit_status, 0);
  EXPECT_NE(r.out.find("suspension.grounded_length_m"), std::string::npos);
  EXPECT_NE(r.out.find("[0, 1)"), std::string::npos);
  EXPECT_NE(r.out.find("--json"), std::string::npos);
  EXPECT_NE(r.out.find("Exit status"), std::string::npos);
}

}  // namespace
}  // namespace tunesim
