// The path follower's pure geometry, with values worked by hand: what it observes of a car
// (heading and forward speed), and its straight-line rule on flat ground (no loop to follow).
#include <gtest/gtest.h>

#include <cmath>

#include "sim_server/driver/path_follower.hpp"
#include "sim_server/physics/track.hpp"

namespace tunesim {
namespace {

// A car yawed 90 deg left: q = (cos 45 deg, 0, 0, sin 45 deg) turns body +x onto world +y, so
// yaw = atan2(1, 0) = pi / 2 = 1.5707963 rad. Moving at 5 m/s along +y is 5 m/s forward; along
// -y it is -5 m/s (reversing); along +x it is 0 (sliding sideways).
TEST(PathFollower, ObservesHeadingAndForwardSpeedOfTheBody) {
  CarState car;
  car.chassis.position_m = Vec3(3, -2, 0.5);
  const double h = std::sqrt(0.5);
  car.chassis.orientation = Quat(h, 0, 0, h);
  car.chassis.velocity_m_per_s = Vec3(0, 5, 0);
  DriverObservation o = observe(car);
  EXPECT_NEAR(o.yaw_rad, 1.5707963267948966, 1e-12);
  EXPECT_NEAR(o.speed_m_per_s, 5.0, 1e-12);
  EXPECT_EQ(o.position_m, Vec3(3, -2, 0.5));
  car.chassis.velocity_m_per_s = Vec3(0, -5, 0);
  EXPECT_NEAR(observe(car).speed_m_per_s, -5.0, 1e-12);
  car.chassis.velocity_m_per_s = Vec3(5, 0, 0);
  EXPECT_NEAR(observe(car).speed_m_per_s, 0.0, 1e-12);
}

// Flat ground has no centre line: hold the wheel straight, half throttle below the top speed
// (30 m/s by default), none at or above it, never brake. No curvature anywhere: the target
// speed is the top speed.
TEST(PathFollower, OnFlatGroundHoldsAStraightLineUpToTheTopSpeed) {
  const Track flat = Track::flat_ground();
  PathFollower driver(flat);
  DriverObservation o;
  o.speed_m_per_s = 10;
  InputValues in = driver.drive(o);
  EXPECT_EQ(in.steer, 0.0);
  EXPECT_EQ(in.throttle, 0.5);
  EXPECT_EQ(in.brake, 0.0);
  o.speed_m_per_s = 30;
  in = driver.drive(o);
  EXPECT_EQ(in.throttle, 0.0);
  EXPECT_EQ(in.brake, 0.0);
  EXPECT_EQ(driver.target_speed_at(123.0), 30.0);
  EXPECT_EQ(driver.progress_m(), 0.0);
}

}  // namespace
}  // namespace tunesim
