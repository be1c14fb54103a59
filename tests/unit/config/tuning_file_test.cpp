// TOML tuning files: round trip, defaults, unknown keys, type and range errors naming file and key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <variant>

#include <unistd.h>

#include "sim_server/config/tuning_file.hpp"
#include "sim_server/tuning/solver.hpp"
#include "tests/unit/tuning/test_helpers.hpp"

namespace tunesim {
namespace {

DesignerParams parse_ok(const std::string& text) {
  auto r = parse_tuning_toml(text, "test.toml");
  if (auto* e = r.if_error()) {
    ADD_FAILURE() << e->message;
    return {};
  }
  return *r;
}

std::string parse_error(const std::string& text) {
  auto r = parse_tuning_toml(text, "test.toml");
  if (auto* e = r.if_error()) return e->message;
  ADD_FAILURE() << "accepted:\n" << text;
  return "";
}

TEST(TuningFile, RoundTripsDefaultsAndVariant) {
  for (const DesignerParams& p : {default_designer_params(), test::variant_params()}) {
    const std::string text = tuning_to_toml(p);
    const DesignerParams back = parse_ok(text);
    EXPECT_EQ(back, p) << text;
    EXPECT_EQ(tuning_to_toml(back), text);
  }
}

TEST(TuningFile, RoundTripsAwkwardNumbersBitForBit) {
  DesignerParams p = default_designer_params();
  p.body.drag_coefficient_n_s2_per_m2 = 0.1 + 0.2;  // 0.30000000000000004
  p.body.mount_height_above_com_m = -1.0 / 3.0;
  p.tyre.contact_stiffness_n_per_m = 1e7;
  p.suspension.max_penetration_m = 0.001;
  p.drivetrain.idle_rpm = 912.3456789012345;
  p.drivetrain.torque_curve_nm[0] = 0.0;
  EXPECT_EQ(parse_ok(tuning_to_toml(p)), p);
}

TEST(TuningFile, SaveAndLoadThroughAFile) {
  const auto path = std::filesystem::temp_directory_path() / ("tunesim_tuning_test_" + std::to_string(::getpid()) + ".toml");
  const DesignerParams p = test::variant_params();
  ASSERT_TRUE(save_tuning_file(path.string(), p).ok());
  auto loaded = load_tuning_file(path.string());
  std::filesystem::remove(path);
  ASSERT_TRUE(loaded.ok());
  EXPECT_EQ(*loaded, p);
}

TEST(TuningFile, MissingKeysTakeDefaultsAndIntegersAreNumbers) {
  EXPECT_EQ(parse_ok(""), default_designer_params());
  const DesignerParams p = parse_ok("[body]\ncar_mass_kg = 1500\n[suspension]\ndamping_factor = 0.75\n");
  DesignerParams expected = default_designer_params();
  expected.body.car_mass_kg = 1500;
  expected.suspension.damping_factor = 0.75;
  EXPECT_EQ(p, expected);
}

TEST(TuningFile, UnknownKeyIsRejectedWithFileLineAndAllowedKeys) {
  const std::string e = parse_error("[suspension]\ndamping_factor = 0.5\nstiffness = 3\n");
  EXPECT_NE(e.find("test.toml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key 'suspension.stiffness'"), std::string::npos) << e;
  EXPECT_NE(e.find("grounded_length_m"), std::string::npos) << e;
}

TEST(TuningFile, UnknownSectionIsRejected) {
  const std::string e = parse_error("[wheels]\nmass = 3\n");
  EXPECT_NE(e.find("unknown section or key 'wheels'"), std::string::npos) << e;
  const std::string top = parse_error("car_mass_kg = 1200\n");
  EXPECT_NE(top.find("'car_mass_kg'"), std::string::npos) << top;
  const std::string not_table = parse_error("body = 3\n");
  EXPECT_NE(not_table.find("must be a table"), std::string::npos) << not_table;
}

TEST(TuningFile, WrongTypesNameKeyValueAndRange) {
  const std::string e = parse_error("[body]\ncar_mass_kg = \"heavy\"\n");
  EXPECT_NE(e.find("test.toml:2: body.car_mass_kg = \"heavy\" is not a number; allowed [300, 5000] kg"),
            std::string::npos)
      << e;
  const std::string b = parse_error("[suspension]\ndamping_factor = true\n");
  EXPECT_NE(b.find("suspension.damping_factor = true is not a number"), std::string::npos) << b;
  const std::string a = parse_error("[drivetrain]\ngear_ratios = 3.5\n");
  EXPECT_NE(a.find("drivetrain.gear_ratios = 3.5 is not an array of numbers"), std::string::npos) << a;
  const std::string el = parse_error("[drivetrain]\ngear_ratios = [3.5, \"two\"]\n");
  EXPECT_NE(el.find("drivetrain.gear_ratios[1] = \"two\" is not a number"), std::string::npos) << el;
}

TEST(TuningFile, OutOfRangeNamesFileLineKeyValueAndRange) {
  const std::string e = parse_error("[body]\n\nwheel_mass_kg = 0.5\n");
  EXPECT_NE(e.find("test.toml:3: body.wheel_mass_kg = 0.5 is not allowed: must be in [1, 60] kg"), std::string::npos)
      << e;
  const std::string g = parse_error("[suspension]\ngrounded_length_m = 0.45\n");
  EXPECT_NE(g.find("test.toml:2: suspension.grounded_length_m = 0.45"), std::string::npos) << g;
  EXPECT_NE(g.find("[min_length_m 0.15, max_length_m 0.4]"), std::string::npos) << g;
}

TEST(TuningFile, SyntaxErrorNamesFileAndLine) {
  const std::string e = parse_error("[body]\ncar_mass_kg = = 3\n");
  EXPECT_NE(e.find("test.toml:2: TOML syntax error"), std::string::npos) << e;
}

TEST(TuningFile, MissingFileIsAnError) {
  auto r = load_tuning_file("/nonexistent/tuning.toml");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().message, "/nonexistent/tuning.toml: cannot open tuning file");
}

TEST(TuningFile, ShippedTuningsLoadAndSolve) {
  auto def = load_tuning_file(test::source_path("data/tunings/default.toml"));
  ASSERT_TRUE(def.ok()) << def.error().message;
  EXPECT_EQ(*def, default_designer_params());
  for (const char* name : {"default", "soft", "stiff", "light_wheels"}) {
    auto r = load_tuning_file(test::source_path(std::string("data/tunings/") + name + ".toml"));
    ASSERT_TRUE(r.ok()) << name << ": " << r.error().message;
    const SolveResult s = solve(*r);
    EXPECT_TRUE(s.ok) << name;
    EXPECT_TRUE(s.stability.effective.stable) << name;
  }
  // The variants really differ: the stiff car rides higher in frequency than the soft one.
  const auto soft = solve(*load_tuning_file(test::source_path("data/tunings/soft.toml")));
  const auto stiff = solve(*load_tuning_file(test::source_path("data/tunings/stiff.toml")));
  EXPECT_GT(stiff.stability.ride_frequency_hz, 1.5 * soft.stability.ride_frequency_hz);
  auto light = load_tuning_file(test::source_path("data/tunings/light_wheels.toml"));
  const SolveResult l = solve(*light);
  EXPECT_TRUE(l.clamps[0].binds);

  auto unstable = load_tuning_file(test::source_path("data/tunings/unstable_example.toml"));
  ASSERT_TRUE(unstable.ok());  // valid, but not stable
  const SolveResult u = solve(*unstable);
  EXPECT_FALSE(u.ok);
  EXPECT_FALSE(u.stability.effective.stable);
}

}  // namespace
}  // namespace tunesim
