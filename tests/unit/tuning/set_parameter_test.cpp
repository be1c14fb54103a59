// set_parameter: the text interface behind `tune set key=value`.
#include <gtest/gtest.h>

#include "sim_server/tuning/parameter_table.hpp"
#include "sim_server/tuning/set_parameter.hpp"

namespace tunesim {
namespace {

TEST(SetParameter, SetsAScalar) {
  DesignerParams p = default_designer_params();
  EXPECT_EQ(set_parameter(p, "suspension.damping_factor", "0.7").message(), "");
  EXPECT_EQ(p.suspension.damping_factor, 0.7);
  EXPECT_EQ(set_parameter(p, "tyre.contact_stiffness_n_per_m", " 2.5e5 ").message(), "");
  EXPECT_EQ(p.tyre.contact_stiffness_n_per_m, 250000.0);
  EXPECT_EQ(set_parameter_assignment(p, "body.car_mass_kg=1500").message(), "");
  EXPECT_EQ(p.body.car_mass_kg, 1500.0);
}

TEST(SetParameter, OutOfRangeNamesKeyValueRangeAndLeavesParamsUnchanged) {
  DesignerParams p = default_designer_params();
  const std::string error = set_parameter(p, "suspension.damping_factor", "1.5").message();
  EXPECT_EQ(error, "suspension.damping_factor = 1.5 is not allowed: must be in [0, 1]");
  EXPECT_EQ(p, default_designer_params());
  const auto parts = set_parameter(p, "suspension.damping_factor", "1.5");
  ASSERT_FALSE(parts.ok());
  EXPECT_EQ(parts.error().field, "suspension.damping_factor");
  EXPECT_EQ(parts.error().value, "1.5");
  EXPECT_EQ(parts.error().range, "[0, 1]");
  EXPECT_EQ(set_parameter(p, "suspension.min_compression_ratio", "1").message(),
            "suspension.min_compression_ratio = 1 is not allowed: must be in [0, 1)");
  EXPECT_NE(set_parameter(p, "body.car_mass_kg", "nan").message(), "");
  EXPECT_EQ(p, default_designer_params());
}

TEST(SetParameter, RejectsUnknownKeysAndNonNumbers) {
  DesignerParams p = default_designer_params();
  const std::string unknown = set_parameter(p, "suspension.stiffness", "1").message();
  EXPECT_EQ(unknown.rfind("unknown tuning parameter 'suspension.stiffness'", 0), 0u) << unknown;
  EXPECT_NE(unknown.find("suspension.damping_factor"), std::string::npos);  // lists the known keys
  EXPECT_EQ(set_parameter(p, "body.car_mass_kg", "heavy").message(),
            "body.car_mass_kg = 'heavy' is not a number; allowed [300, 5000] kg");
  EXPECT_NE(set_parameter(p, "body.car_mass_kg", "1200kg").message(), "");
  EXPECT_NE(set_parameter(p, "body.car_mass_kg", "").message(), "");
  EXPECT_NE(set_parameter_assignment(p, "body.car_mass_kg").message(), "");
  EXPECT_EQ(p, default_designer_params());
}

TEST(SetParameter, SetsArrays) {
  DesignerParams p = default_designer_params();
  EXPECT_EQ(set_parameter(p, "drivetrain.gear_ratios", "[3.2, 2.0, 1.4]").message(), "");
  EXPECT_EQ(p.drivetrain.gear_ratios, (std::vector<double>{3.2, 2.0, 1.4}));
  EXPECT_EQ(set_parameter(p, "drivetrain.gear_ratios", "3,2").message(), "");
  EXPECT_EQ(p.drivetrain.gear_ratios, (std::vector<double>{3, 2}));
  EXPECT_EQ(set_parameter(p, "drivetrain.gear_ratios", "3, x").message(),
            "drivetrain.gear_ratios[1] = 'x' is not a number; expected comma-separated numbers in [0.3, 10]");
  EXPECT_EQ(set_parameter(p, "drivetrain.gear_ratios", "3, 20").message(),
            "drivetrain.gear_ratios[1] = 20 is not allowed: must be in [0.3, 10]");
  EXPECT_EQ(set_parameter(p, "drivetrain.gear_ratios", "[]").message(),
            "drivetrain.gear_ratios has 0 elements: must have 1 to 8");
  EXPECT_EQ(set_parameter(p, "drivetrain.gear_ratios", "9,8,7,6,5,4,3,2,1").message(),
            "drivetrain.gear_ratios has 9 elements: must have 1 to 8");
  EXPECT_EQ(p.drivetrain.gear_ratios, (std::vector<double>{3, 2}));
}

TEST(SetParameter, EveryTableKeyIsSettable) {
  for (const auto& info : parameter_table()) {
    DesignerParams p = default_designer_params();
    if (info.kind == ParameterKind::kScalar) {
      EXPECT_EQ(set_parameter(p, info.key(), format_number(info.min_value)).message(), "") << info.key();
      EXPECT_EQ(info.get(p), info.min_value);
    } else {
      std::string text;
      for (double v : info.default_values) append_item(text, format_number(v), ",");
      EXPECT_EQ(set_parameter(p, info.key(), text).message(), "") << info.key();
      EXPECT_EQ(info.get_array(p), info.default_values);
    }
  }
}

}  // namespace
}  // namespace tunesim
