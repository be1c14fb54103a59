// The seed's asymmetry bug must not come back: steering +s and -s on the mirror-symmetric
// flat ground give mirrored trajectories (y -> -y), also when the car hits mirrored blockers.
#include <cmath>

#include "physics_test_support.hpp"

namespace tunesim {
namespace {

// Reflection y -> -y: quaternion (w, x, y, z) -> (w, -x, y, -z); angular velocity likewise;
// wheel i <-> its left/right partner.
void expect_mirrored(const World& left, const World& right) {
  const ChassisState& a = left.car.chassis;
  const ChassisState& b = right.car.chassis;
  const double tol = 1e-9;
  EXPECT_NEAR(a.position_m.x(), b.position_m.x(), tol);
  EXPECT_NEAR(a.position_m.y(), -b.position_m.y(), tol);
  EXPECT_NEAR(a.position_m.z(), b.position_m.z(), tol);
  EXPECT_NEAR(a.velocity_m_per_s.x(), b.velocity_m_per_s.x(), tol);
  EXPECT_NEAR(a.velocity_m_per_s.y(), -b.velocity_m_per_s.y(), tol);
  EXPECT_NEAR(a.orientation.w(), b.orientation.w(), tol);
  EXPECT_NEAR(a.orientation.x(), -b.orientation.x(), tol);
  EXPECT_NEAR(a.orientation.y(), b.orientation.y(), tol);
  EXPECT_NEAR(a.orientation.z(), -b.orientation.z(), tol);
  EXPECT_NEAR(a.angular_velocity_rad_per_s.x(), -b.angular_velocity_rad_per_s.x(), tol);
  EXPECT_NEAR(a.angular_velocity_rad_per_s.z(), -b.angular_velocity_rad_per_s.z(), tol);
  const int mirror[kWheelCount] = {1, 0, 3, 2};
  for (int i = 0; i < kWheelCount; ++i) {
    EXPECT_NEAR(left.car.wheels[i].suspension_length_m, right.car.wheels[mirror[i]].suspension_length_m, tol);
    EXPECT_NEAR(left.car.wheels[i].spin_rad_per_s, right.car.wheels[mirror[i]].spin_rad_per_s, tol);
  }
}

TEST(Symmetry, MirroredSteeringGivesMirroredTrajectoriesAfter10Seconds) {
  const Track ground = testing::load_track("flat.toml");
  const PhysicsParams p = testing::default_physics();
  World left = make_world(ground, p), right = make_world(ground, p);
  TickInputs in_left, in_right;
  TickReport rep;
  double max_abs_y = 0;
  for (int tick = 0; tick < 10000; ++tick) {
    const double s = 0.4 * std::sin(tick * 0.0015);   // weaving, both directions
    in_left.values = {0.6, 0, s, 0};
    in_right.values = {0.6, 0, -s, 0};
    if (tick > 7000) in_left.values.brake = in_right.values.brake = 0.3;
    step_world(left, ground, in_left, rep);
    step_world(right, ground, in_right, rep);
    max_abs_y = std::max(max_abs_y, std::abs(left.car.chassis.position_m.y()));
  }
  EXPECT_GT(max_abs_y, 5.0) << "the car did not turn: the test would prove nothing";
  expect_mirrored(left, right);
}

// Mirror-symmetric plane with a 10 cm bump across it, bollards at y = +-2.8 and walls along
// y = +-6: steering left at +s and right at -s, the car crosses the bump, clips the bollard and
// hits the wall at an angle (~30 degrees), then scrapes along it. The seed's bug 1 was here.
TEST(Symmetry, MirroredRunsIntoMirroredBlockersStayMirrored) {
  TrackDescription d;
  d.name = "mirror_plane";
  d.flat_plane = true;
  d.half_width_m = 1000;
  d.bumps = {{6.0, 3.0, 0.1}};
  d.bollards = {{14.0, 2.8, 0.3, 1.0, {0, 0, 0}}, {14.0, -2.8, 0.3, 1.0, {0, 0, 0}}};
  d.walls = {{-20.0, 200.0, 6.0, 1.0}, {-20.0, 200.0, -6.0, 1.0}};
  const Track plane(d);
  const PhysicsParams p = testing::default_physics();
  World left = make_world(plane, p), right = make_world(plane, p);
  TickInputs in_left, in_right;
  TickReport rep_left, rep_right;
  bool bump_crossed = false;
  for (int tick = 0; tick < 10000; ++tick) {
    const double s = tick < 6000 ? 0.12 : 0.3 * std::sin(tick * 0.004);
    in_left.values = {0.5, 0, s, 0};
    in_right.values = {0.5, 0, -s, 0};
    step_world(left, plane, in_left, rep_left);
    step_world(right, plane, in_right, rep_right);
    bump_crossed = bump_crossed || left.car.wheels[0].contact_point_m.z() > 0.05;
  }
  EXPECT_TRUE(bump_crossed) << "the car never drove over the bump";
  EXPECT_GE(left.car.counters.blocker_hits, 2u) << "the run must hit the bollard and the wall";
  EXPECT_EQ(left.car.counters.blocker_hits, right.car.counters.blocker_hits);
  expect_mirrored(left, right);
}

}  // namespace
}  // namespace tunesim
