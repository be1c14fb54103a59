// Every validation error names the parameter, the value and the allowed range.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <optional>

#include "sim_server/tuning/parameter_table.hpp"
#include "sim_server/tuning/solver.hpp"
#include "sim_server/tuning/validation.hpp"
#include "test_helpers.hpp"

namespace tunesim {
namespace {

// A copy, so that find_error(validate(p), ...) never points into a destroyed temporary.
std::optional<Error> find_error(const std::vector<Error>& errors, const std::string& parameter) {
  for (const auto& e : errors) {
    if (e.field == parameter) return e;
  }
  return std::nullopt;
}

std::string all(const std::vector<Error>& errors) {
  std::string s;
  for (const auto& e : errors) s += e.message + "\n";
  return s;
}

TEST(TuningValidation, DefaultsAndVariantAreValid) {
  EXPECT_TRUE(validate(default_designer_params()).empty()) << all(validate(default_designer_params()));
  EXPECT_TRUE(validate(test::variant_params()).empty()) << all(validate(test::variant_params()));
}

TEST(TuningValidation, EveryScalarOutsideItsRangeIsNamed) {
  for (const auto& info : parameter_table()) {
    if (info.kind != ParameterKind::kScalar) continue;
    const double span = info.max_value - info.min_value;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (double bad : {info.min_value - 0.01 * span, info.max_value + 0.01 * span, nan}) {
      DesignerParams p = default_designer_params();
      info.scalar(p) = bad;
      const auto errors = validate(p);
      const auto e = find_error(errors, info.key());
      ASSERT_TRUE(e.has_value()) << info.key() << " = " << bad << " not rejected; got:\n" << all(errors);
      EXPECT_EQ(e->value, format_number(bad));
      EXPECT_NE(e->range.find(info.range_text()), std::string::npos) << e->range;
      EXPECT_NE(e->message.find(info.key()), std::string::npos) << e->message;
      EXPECT_NE(e->message.find(format_number(bad)), std::string::npos) << e->message;
      EXPECT_NE(e->message.find(info.range_text()), std::string::npos) << e->message;
      EXPECT_FALSE(solve(p).ok) << info.key();
    }
  }
}

TEST(TuningValidation, RangeEndsAreInclusiveExceptMinCompressionRatioMax) {
  for (const auto& info : parameter_table()) {
    if (info.kind != ParameterKind::kScalar) continue;
    EXPECT_TRUE(info.in_range(info.min_value)) << info.key();
    EXPECT_EQ(info.in_range(info.max_value), info.key() != "suspension.min_compression_ratio") << info.key();
  }
  DesignerParams p = default_designer_params();
  p.suspension.min_compression_ratio = 1.0;
  const auto e = find_error(validate(p), "suspension.min_compression_ratio");
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->range, "in [0, 1)");
}

TEST(TuningValidation, ArrayElementsOutsideTheirRangeAreNamedWithIndex) {
  DesignerParams p = default_designer_params();
  p.drivetrain.torque_curve_nm[2] = -5;
  p.drivetrain.gear_ratios[4] = 0.1;
  const auto errors = validate(p);
  const auto nm = find_error(errors, "drivetrain.torque_curve_nm[2]");
  ASSERT_TRUE(nm.has_value()) << all(errors);
  EXPECT_EQ(nm->value, "-5");
  EXPECT_EQ(nm->range, "in [0, 5000] N m");
  ASSERT_TRUE(find_error(errors, "drivetrain.gear_ratios[4]").has_value()) << all(errors);
}

TEST(TuningValidation, ArrayCountsAreLimited) {
  DesignerParams p = default_designer_params();
  p.drivetrain.torque_curve_rpm.clear();
  p.drivetrain.torque_curve_nm.clear();
  for (int i = 0; i < 13; ++i) {
    p.drivetrain.torque_curve_rpm.push_back(1000 + 500 * i);
    p.drivetrain.torque_curve_nm.push_back(200);
  }
  p.drivetrain.gear_ratios = {5, 4, 3, 2.5, 2, 1.6, 1.3, 1.1, 0.95};
  p.drivetrain.shift_down_rpm = 2000;
  const auto errors = validate(p);
  const auto rpm = find_error(errors, "drivetrain.torque_curve_rpm");
  ASSERT_TRUE(rpm.has_value()) << all(errors);
  EXPECT_EQ(rpm->value, "13 elements");
  EXPECT_EQ(rpm->range, "2 to 12 elements");
  const auto gears = find_error(errors, "drivetrain.gear_ratios");
  ASSERT_TRUE(gears.has_value()) << all(errors);
  EXPECT_EQ(gears->range, "1 to 8 elements");

  DesignerParams empty = default_designer_params();
  empty.drivetrain.gear_ratios.clear();
  ASSERT_TRUE(find_error(validate(empty), "drivetrain.gear_ratios").has_value());
}

TEST(TuningValidation, TorqueCurveMustHaveOneTorquePerRpm) {
  DesignerParams p = default_designer_params();
  p.drivetrain.torque_curve_nm.pop_back();
  const auto e = find_error(validate(p), "drivetrain.torque_curve_nm");
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->value, "6 elements");
  EXPECT_NE(e->range.find("7 elements"), std::string::npos);
}

TEST(TuningValidation, TorqueCurveRpmMustStrictlyIncrease) {
  DesignerParams p = default_designer_params();
  p.drivetrain.torque_curve_rpm[3] = 3000;  // equal to [2]
  const auto e = find_error(validate(p), "drivetrain.torque_curve_rpm[3]");
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->value, "3000");
  EXPECT_EQ(e->range, "> drivetrain.torque_curve_rpm[2] 3000");
}

TEST(TuningValidation, GearRatiosMustStrictlyDecrease) {
  DesignerParams p = default_designer_params();
  p.drivetrain.gear_ratios = {3.5, 2.2, 2.4, 1.1, 0.9};
  ASSERT_TRUE(find_error(validate(p), "drivetrain.gear_ratios[2]").has_value());
}

TEST(TuningValidation, MinLengthMustBeBelowMaxLength) {
  DesignerParams p = default_designer_params();
  p.suspension.min_length_m = 0.4;
  const auto e = find_error(validate(p), "suspension.min_length_m");
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->range, "< suspension.max_length_m 0.4 m");
}

TEST(TuningValidation, GroundedLengthMustLieInTheTravel) {
  for (double grounded : {0.1, 0.41}) {
    DesignerParams p = default_designer_params();
    p.suspension.grounded_length_m = grounded;
    const auto e = find_error(validate(p), "suspension.grounded_length_m");
    ASSERT_TRUE(e.has_value()) << grounded;
    EXPECT_EQ(e->value, format_number(grounded));
    EXPECT_EQ(e->range, "in [min_length_m 0.15, max_length_m 0.4] m");
  }
}

// An error about one parameter names the ones it depends on, and what moving them does.
TEST(TuningValidation, TravelErrorsNameTheRelatedParametersAndTheSpringRate) {
  DesignerParams p = default_designer_params();
  p.suspension.grounded_length_m = 0.1;  // below min_length_m 0.15
  auto e = find_error(validate(p), "suspension.grounded_length_m");
  ASSERT_TRUE(e.has_value());
  EXPECT_NE(e->message.find("lower suspension.min_length_m below 0.1 m"), std::string::npos) << e->message;
  EXPECT_NE(e->message.find("elasticity = car_mass_kg g / (4 (rest length - grounded_length_m))"), std::string::npos)
      << e->message;
  p.suspension.grounded_length_m = 0.41;  // beyond max_length_m 0.4
  e = find_error(validate(p), "suspension.grounded_length_m");
  ASSERT_TRUE(e.has_value());
  EXPECT_NE(e->message.find("raise suspension.max_length_m above 0.41 m (it moves the rest length too)"),
            std::string::npos)
      << e->message;
  p = default_designer_params();
  p.suspension.min_length_m = 0.4;
  e = find_error(validate(p), "suspension.min_length_m");
  ASSERT_TRUE(e.has_value());
  EXPECT_NE(e->message.find("raise max_length_m"), std::string::npos) << e->message;
  EXPECT_NE(e->message.find("rest length = max_length_m / (1 - min_compression_ratio)"), std::string::npos)
      << e->message;
}

TEST(TuningValidation, GroundedLengthMustBeBelowRestLength) {
  // min_compression_ratio 0 puts the rest length at max_length: grounded = max_length has no
  // static compression, so the spring would need infinite elasticity.
  DesignerParams p = default_designer_params();
  p.suspension.min_compression_ratio = 0.0;
  p.suspension.grounded_length_m = 0.4;
  const auto errors = validate(p);
  const auto e = find_error(errors, "suspension.grounded_length_m");
  ASSERT_TRUE(e.has_value()) << all(errors);
  EXPECT_EQ(e->range, "< rest length 0.4 m");
  EXPECT_FALSE(solve(p).ok);
  p.suspension.grounded_length_m = 0.39;
  EXPECT_TRUE(validate(p).empty()) << all(validate(p));
}

TEST(TuningValidation, EngineSpeedsMustBeOrdered) {
  {
    DesignerParams p = default_designer_params();
    p.drivetrain.shift_down_rpm = 800;  // below idle 900
    ASSERT_TRUE(find_error(validate(p), "drivetrain.shift_down_rpm").has_value());
  }
  {
    DesignerParams p = default_designer_params();
    p.drivetrain.shift_up_rpm = 2500;  // below shift down 2600
    ASSERT_TRUE(find_error(validate(p), "drivetrain.shift_up_rpm").has_value());
  }
  {
    DesignerParams p = default_designer_params();
    p.drivetrain.redline_rpm = 6000;  // below shift up 6300
    const auto e = find_error(validate(p), "drivetrain.redline_rpm");
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->range, ">= shift_up_rpm 6300 rpm");
  }
  {
    DesignerParams p = default_designer_params();
    p.drivetrain.redline_rpm = 7500;  // beyond the torque curve's last point 7000
    const auto e = find_error(validate(p), "drivetrain.redline_rpm");
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->range, "<= last torque_curve_rpm point 7000 rpm");
  }
}

TEST(TuningValidation, GearboxThatWouldHuntIsRejected) {
  DesignerParams p = default_designer_params();
  p.drivetrain.shift_down_rpm = 4000;  // 6300 * 2.2 / 3.5 = 3960 < 4000
  const auto e = find_error(validate(p), "drivetrain.shift_down_rpm");
  ASSERT_TRUE(e.has_value());
  EXPECT_NE(e->range.find("3960"), std::string::npos) << e->range;
}

TEST(TuningValidation, TickDtIsValidated) {
  for (double dt : {0.0, -0.001, 0.06, std::numeric_limits<double>::quiet_NaN()}) {
    const SolveResult r = solve(default_designer_params(), dt, true);
    EXPECT_FALSE(r.ok) << dt;
    ASSERT_FALSE(r.errors.empty());
    EXPECT_EQ(r.errors[0].field, "tick_dt_s");
    EXPECT_EQ(r.errors[0].range, "in (0, 0.05] s");
  }
  EXPECT_TRUE(solve(default_designer_params(), 0.0005).ok);
}

TEST(TuningValidation, AllErrorsAreReportedAtOnce) {
  DesignerParams p = default_designer_params();
  p.body.car_mass_kg = 100;
  p.suspension.damping_factor = 2;
  p.tyre.radius_m = 0;
  const auto errors = validate(p);
  EXPECT_TRUE(find_error(errors, "body.car_mass_kg").has_value());
  EXPECT_TRUE(find_error(errors, "suspension.damping_factor").has_value());
  EXPECT_TRUE(find_error(errors, "tyre.radius_m").has_value());
}

}  // namespace
}  // namespace tunesim
