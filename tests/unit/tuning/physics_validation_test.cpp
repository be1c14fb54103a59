// Physics parameters from outside solve() (replay files): every solved tuning in data/tunings
// passes, and each kind of damage is named with its field, value and allowed range. Also the
// tuning file's integer reading: an integer a double cannot hold exactly is an error, never 0.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <variant>

#include "sim_server/config/tuning_file.hpp"
#include "sim_server/tuning/physics_validation.hpp"
#include "sim_server/tuning/solver.hpp"
#include "test_helpers.hpp"

namespace tunesim {
namespace {

std::string joined(const std::vector<Error>& errors) {
  std::string s;
  for (const auto& e : errors) s += e.message + "\n";
  return s;
}

PhysicsParams solved(const std::string& file, double dt) {
  auto r = load_tuning_file(test::source_path("data/tunings/" + file));
  EXPECT_TRUE(r.ok()) << file;
  if (!r.ok()) return {};
  const SolveResult s = solve(*r, dt, true);  // forced: the unstable example too
  return s.physics;
}

TEST(PhysicsValidation, EverySolvedTuningPasses) {
  for (const char* f : {"default.toml", "soft.toml", "stiff.toml", "light_wheels.toml", "unstable_example.toml"})
    for (double dt : {0.001, 0.002}) {
      const auto errors = validate_physics(solved(f, dt), dt);
      EXPECT_TRUE(errors.empty()) << f << " dt " << dt << ":\n" << joined(errors);
    }
}

TEST(PhysicsValidation, DamageIsNamedWithFieldValueAndRange) {
  const PhysicsParams good = solved("default.toml", 0.001);
  struct Case {
    void (*edit)(PhysicsParams&);
    const char* expect;
  };
  const Case cases[] = {
      {[](PhysicsParams& p) { p.body.car_mass_kg = std::nan(""); }, "body.car_mass_kg = nan is not allowed: must be finite"},
      {[](PhysicsParams& p) { p.body.car_mass_kg = -1; }, "body.car_mass_kg = -1 is not allowed: must be in (0, 100000] kg"},
      {[](PhysicsParams& p) { p.tick_dt_s = 0; }, "tick_dt_s = 0 is not allowed: must be 0.001 s, this daemon's step time"},
      {[](PhysicsParams& p) { p.tick_dt_s = 1000; }, "tick_dt_s = 1000 is not allowed: must be 0.001 s"},
      {[](PhysicsParams& p) { p.tyre.radius_m = std::numeric_limits<double>::infinity(); }, "tyre.radius_m = inf is not allowed: must be finite"},
      {[](PhysicsParams& p) { p.drivetrain.gear_count = 2147483647; }, "drivetrain.gear_count = 2147483647 is not allowed: must be in [1, 8]"},
      {[](PhysicsParams& p) { p.drivetrain.torque_point_count = -3; }, "drivetrain.torque_point_count = -3 is not allowed"},
      {[](PhysicsParams& p) { p.suspension.min_length_m = 0.9; }, "suspension.min_length_m = 0.9 is not allowed: must be < suspension.max_length_m"},
      {[](PhysicsParams& p) { p.body.inertia_kg_m2.y() = 0; }, "body.inertia_kg_m2.y = 0 is not allowed: must be in (0, 1000000000] kg m^2"},
  };
  for (const auto& c : cases) {
    PhysicsParams p = good;
    c.edit(p);
    const std::string all = joined(validate_physics(p, 0.001));
    EXPECT_NE(all.find(c.expect), std::string::npos) << all;
  }
}

TEST(TuningFileNumbers, AnIntegerADoubleCannotHoldIsAnErrorNamingKeyAndValue) {
  auto r = parse_tuning_toml("[suspension]\ndamping_factor = 9007199254740993\n", "big.toml");
  ASSERT_FALSE(r.ok()) << "accepted (and read as what?)";
  const std::string msg = r.error().message;
  EXPECT_NE(msg.find("big.toml:2: suspension.damping_factor = 9007199254740993 is an integer that a double cannot hold "
                     "exactly"),
            std::string::npos)
      << msg;
  // 2^53 itself is exact: read as that number (and then refused by the range check, not as 0).
  auto exact = parse_tuning_toml("[suspension]\ndamping_factor = 9007199254740992\n", "exact.toml");
  if (auto* e = exact.if_error()) {
    EXPECT_NE(e->message.find("9007199254740992"), std::string::npos) << e->message;
  }
  auto one = parse_tuning_toml("[suspension]\ndamping_factor = 1\n", "one.toml");
  ASSERT_TRUE(one.ok()) << one.error().message;
  EXPECT_EQ(one->suspension.damping_factor, 1.0);
}

}  // namespace
}  // namespace tunesim
