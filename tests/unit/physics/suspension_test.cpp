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

// The run-time damper clamp. Pure damping y' = -(c/m) y under one RK4 step multiplies y by
// R(-z) = 1 - z + z^2/2 - z^3/6 + z^4/24, z = c dt / m: z = 1 gives 0.375, z = 10 gives 291
// (RK4 is stable only up to z = 2.785). A raw physics tuning asks for a suspension damper of
// 10 m_eff / dt; with the clamp at m_eff / dt every relative velocity shrinks by 0.375 without
// changing sign; without the clamp it would grow 291-fold. m_eff = (300 * 10) / (300 + 10) =
// 9.677 kg, so the allowed damper is 9,677 N s/m, and the clamp is reported by name.
TEST(Suspension, DamperClampKeepsPureDampingInsideTheRk4Region) {
  PhysicsParams p = testing::default_physics();
  const double m_eff = 300.0 * 10.0 / 310.0;
  ASSERT_EQ(p.body.car_mass_kg, 1200.0);
  ASSERT_EQ(p.body.wheel_mass_kg, 10.0);
  p.suspension.damper_n_s_per_m = 10 * m_eff / p.tick_dt_s;
  p.suspension.compressed_damper_n_s_per_m = 0;
  p.suspension.elasticity_n_per_m = 0;  // only damping: no springs, no gravity, car in the air
  p.suspension.compressed_elasticity_n_per_m = 0;
  p.gravity_m_per_s2 = 0;
  const Track ground = Track::flat_ground();
  for (double v0 : {-3.0, -0.5, 0.01, 0.5, 3.0}) {
    World w = make_world(ground, p);
    w.car.chassis.position_m.z() += 5.0;
    for (auto& wheel : w.car.wheels) wheel.suspension_velocity_m_per_s = v0;
    TickInputs in;
    TickReport rep;
    step_world(w, ground, in, rep);
    for (int i = 0; i < kWheelCount; ++i) {
      // L' is the relative velocity; along the axis the chassis (M) and the four wheels push on
      // each other, so L'' = -c L' (1/m_w + 4/M) = -c L' / m_eff: exactly R(-1) = 0.375 per step.
      const double v1 = w.car.wheels[i].suspension_velocity_m_per_s;
      EXPECT_NEAR(v1 / v0, 0.375, 1e-6) << "v0=" << v0 << " v1=" << v1;
    }
    const ClampCounter& c = w.car.counters.clamps[static_cast<int>(ClampName::SuspensionDamper)];
    EXPECT_EQ(c.ticks, 1u);
    EXPECT_NEAR(c.requested, 96774.2, 0.1);
    EXPECT_NEAR(c.allowed, 9677.42, 0.01);
    EXPECT_EQ(w.car.counters.damper_clamp_hits, 1u);
  }
}

// The solver and the physics use one limit function: a solved tuning's clamped damper is exactly
// the allowed value the physics would apply (2 kg wheel, damping factor 1: requested
// 2 sqrt(k M/4) = 2 sqrt(14,715 * 300) = 4,202 N s/m > m_eff / dt = 300 * 2 / 302 / 0.001 = 1,987).
TEST(Suspension, SolverClampsWithThePhysicsLimit) {
  DesignerParams d = default_designer_params();
  d.body.wheel_mass_kg = 2;
  d.suspension.damping_factor = 1;
  const PhysicsParams p = testing::solved(d);
  EXPECT_NEAR(p.suspension.damper_n_s_per_m, 300.0 * 2.0 / 302.0 / 0.001, 1e-6);
  EXPECT_EQ(p.suspension.damper_n_s_per_m, damper_limit_n_s_per_m(300.0 * 2.0 / 302.0, 0.001));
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
