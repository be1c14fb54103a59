// Idle ride height and the damper clamp.
#include <cmath>

#include "physics_test_support.hpp"
#include "sim_server/physics/car_physics.hpp"

namespace tunesim {
namespace {
using testing::solved;

void expect_settles_at_grounded_length(const DesignerParams& d) {
  const Track ground = Track::flat_ground();
  World w = make_world(ground, solved(d));
  w.car.chassis.position_m.z() += 0.05;  // dropped from 5 cm so it has to settle
  TickInputs in;
  TickReport rep;
  for (int i = 0; i < 8000; ++i) step_world(w, ground, in, rep);
  for (int i = 0; i < kWheelCount; ++i) {
    EXPECT_NEAR(w.car.wheels[i].suspension_length_m, d.suspension.grounded_length_m, 1e-3) << "wheel " << i;
    EXPECT_LT(std::abs(w.car.wheels[i].suspension_velocity_m_per_s), 1e-3);
  }
}

TEST(Suspension, IdleCarSettlesAtGroundedLengthForDefaultTuning) {
  expect_settles_at_grounded_length(default_designer_params());
}

TEST(Suspension, IdleCarSettlesAtGroundedLengthForLowSoftTuning) {
  DesignerParams d = default_designer_params();
  d.suspension.grounded_length_m = 0.22;
  d.suspension.damping_factor = 0.3;
  d.body.car_mass_kg = 900;
  expect_settles_at_grounded_length(d);
}

TEST(Suspension, IdleCarSettlesAtGroundedLengthForHeavyLightWheelTuning) {
  DesignerParams d = default_designer_params();
  d.suspension.grounded_length_m = 0.36;
  d.body.car_mass_kg = 2000;
  d.body.wheel_mass_kg = 2;
  d.suspension.damping_factor = 1.0;
  expect_settles_at_grounded_length(d);
}

// A 2 kg wheel with damping factor 1, deep in the bump-stop range where both dampers act:
// the requested damping is far beyond c dt / m_eff = 1, yet the suspension velocity keeps its
// sign and shrinks within one step.
TEST(Suspension, DampingNeverReversesRelativeVelocityInOneStep) {
  DesignerParams d = default_designer_params();
  d.body.wheel_mass_kg = 2;
  d.suspension.damping_factor = 1;
  d.suspension.compressed_damping_factor = 1;
  PhysicsParams p = solved(d);
  const double quarter = p.body.car_mass_kg / 4, m_w = p.body.wheel_mass_kg;
  const double m_eff = quarter * m_w / (quarter + m_w);
  EXPECT_LE(p.suspension.damper_n_s_per_m * p.tick_dt_s / m_eff, 1.0 + 1e-12);
  EXPECT_LE(p.suspension.compressed_damper_n_s_per_m * p.tick_dt_s / m_eff, 1.0 + 1e-12);
  // Only damping: no springs, no gravity, car in the air.
  p.suspension.elasticity_n_per_m = 0;
  p.suspension.compressed_elasticity_n_per_m = 0;
  p.gravity_m_per_s2 = 0;
  const Track ground = Track::flat_ground();
  for (double length : {p.suspension.min_length_m - 0.02, p.suspension.grounded_length_m}) {
    for (double v0 : {-20.0, -3.0, -0.5, -0.01, 0.01, 0.5, 3.0, 20.0}) {
      World w = make_world(ground, p);
      w.car.chassis.position_m.z() += 5.0;
      for (auto& wheel : w.car.wheels) {
        wheel.suspension_length_m = length;
        wheel.suspension_velocity_m_per_s = v0;
      }
      TickInputs in;
      TickReport rep;
      step_world(w, ground, in, rep);
      for (int i = 0; i < kWheelCount; ++i) {
        const double v1 = w.car.wheels[i].suspension_velocity_m_per_s;
        EXPECT_GT(v1 * v0, 0) << "reversed: v0=" << v0 << " v1=" << v1 << " length " << length;
        EXPECT_LT(std::abs(v1), std::abs(v0)) << "grew: v0=" << v0 << " v1=" << v1;
      }
    }
  }
}

}  // namespace
}  // namespace tunesim

namespace tunesim {
namespace {

// A forced, wildly unstable tuning must not leave NaN in the world: the car is reset and the
// tick reports it.
TEST(Robustness, NonFiniteStateResetsTheCarAndIsReported) {
  const Track ground = Track::flat_ground();
  PhysicsParams p = testing::default_physics();
  p.suspension.compressed_elasticity_n_per_m = 1e12;  // far outside the RK4 region
  p.suspension.elasticity_n_per_m = 1e12;
  World w = make_world(ground, p);
  TickInputs in;
  TickReport rep;
  bool reported = false;
  for (int i = 0; i < 2000 && !reported; ++i) {
    step_world(w, ground, in, rep);
    for (const SimEvent& e : rep.events) reported = reported || e.kind == SimEventKind::StateNotFinite;
    ASSERT_TRUE(w.car.chassis.position_m.allFinite()) << "tick " << w.tick;
  }
  EXPECT_TRUE(reported);
}

}  // namespace
}  // namespace tunesim
