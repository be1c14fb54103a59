// The seed's experiment: lighter wheels with the same designer parameters. For 2, 5 and 10 kg
// the solver re-derives the springs (k = M g / (4 (rest - grounded)) does not depend on m_w), the
// idle car sits at the grounded length, and the gym lap completes. Grip losses and the airborne
// fraction per wheel are recorded as test properties for the README's table.
#include <cmath>
#include <cstdio>

#include "physics_test_support.hpp"
#include "sim_server/driver/path_follower.hpp"
#include "sim_server/physics/car_physics.hpp"

namespace tunesim {
namespace {

class WheelMass : public ::testing::TestWithParam<double> {};

TEST_P(WheelMass, IdleCarSitsAtTheGroundedLength) {
  DesignerParams d = default_designer_params();
  d.body.wheel_mass_kg = GetParam();
  const Track ground = Track::flat_ground();
  World w = make_world(ground, testing::solved(d));
  w.car.chassis.position_m.z() += 0.05;  // dropped from 5 cm so it has to settle
  TickInputs in;
  TickReport rep;
  for (int i = 0; i < 8000; ++i) step_world(w, ground, in, rep);
  for (int i = 0; i < kWheelCount; ++i)
    EXPECT_NEAR(w.car.wheels[i].suspension_length_m, d.suspension.grounded_length_m, 1e-3) << "wheel " << i;
}

TEST_P(WheelMass, GymLapCompletes) {
  DesignerParams d = default_designer_params();
  d.body.wheel_mass_kg = GetParam();
  const PhysicsParams p = testing::solved(d);
  const Track track = testing::load_track("gym.toml");
  World w = make_world(track, p);
  DriverSettings settings;
  settings.max_steer_angle_rad = p.drivetrain.max_steer_angle_rad;
  settings.wheelbase_m = p.body.mount_m[0].x() - p.body.mount_m[2].x();
  PathFollower driver(track, settings);
  TickInputs in;
  TickReport rep;
  uint64_t grip_losses = 0, airborne[kWheelCount] = {0, 0, 0, 0};
  while (!driver.lap_completed() && w.tick < 300000) {
    in.values = driver.drive(observe(w.car));
    step_world(w, track, in, rep);
    for (const SimEvent& e : rep.events) grip_losses += e.kind == SimEventKind::GripLost;
    for (int i = 0; i < kWheelCount; ++i) airborne[i] += !w.car.wheels[i].in_contact;
  }
  ASSERT_TRUE(driver.lap_completed()) << "lap not completed in 300 s with " << GetParam() << " kg wheels";
  char line[256];
  std::snprintf(line, sizeof line, "wheel %.0f kg: lap %.1f s, grip losses %llu, airborne %% fl %.2f fr %.2f rl %.2f rr %.2f",
                GetParam(), w.tick * 1e-3, static_cast<unsigned long long>(grip_losses), 100.0 * airborne[0] / w.tick,
                100.0 * airborne[1] / w.tick, 100.0 * airborne[2] / w.tick, 100.0 * airborne[3] / w.tick);
  std::printf("%s\n", line);
  RecordProperty("summary", line);
  for (int i = 0; i < kWheelCount; ++i) EXPECT_LT(airborne[i], w.tick / 100) << "wheel " << i << " airborne > 1 %";
}

INSTANTIATE_TEST_SUITE_P(TwoFiveTen, WheelMass, ::testing::Values(2.0, 5.0, 10.0));

}  // namespace
}  // namespace tunesim
