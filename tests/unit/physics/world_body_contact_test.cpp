// The body collides with the world: a car dropped on its roof, dropped flat from a height, or
// driven over a crest tall enough to bottom it out is held up by its body, never passes through.
#include <cmath>

#include "sim_server/physics/body_contact.hpp"
#include "world_test_support.hpp"

namespace tunesim {
namespace {

Track plane_with_bump(double height_m, double length_m) {
  TrackDescription d;
  d.name = "crest";
  d.flat_plane = true;
  d.half_width_m = 1000;
  d.bumps.push_back({30.0, length_m, height_m});
  return Track(d);
}

TEST(BodyContact, CarDroppedOnItsRoofRestsOnItsRoof) {
  const Track track = Track::flat_ground();
  World w = make_world(track, testing::default_physics());
  w.car = car_at_rest(w.params, track, Vec3(0, 0, 0), 0);
  // Upside down (rolled 180 degrees about x), roof 0.5 m above the ground.
  const double hz = w.params.body.half_extents_m.z();
  w.car.chassis.orientation = Quat(Eigen::AngleAxisd(kPi, Vec3::UnitX()));
  w.car.chassis.position_m = Vec3(0, 0, hz + 0.5);
  TickInputs in;
  TickReport rep;
  double least = 1e9;
  for (int tick = 0; tick < 4000; ++tick) {
    step_world(w, track, in, rep);
    least = std::min(least, testing::min_corner_clearance_m(w, track));
  }
  // Falling 0.5 m: impact at sqrt(2 g 0.5) = 3.1 m/s on four corners of k = 1e7 N/m; undamped
  // the peak would be v sqrt(M / 4k) = 3.1 * sqrt(1200 / 4e7) = 1.7 cm, damping makes it less.
  EXPECT_GT(least, -0.017) << "a roof corner sank into the ground";
  // At rest on the roof: the centre of mass half a box height up, less the static sag
  // M g / (4 k) = 1200 * 9.81 / 4e7 = 0.3 mm (the wheels hang in the air above).
  EXPECT_NEAR(w.car.chassis.position_m.z(), hz - 1200 * 9.81 / 4e7, 0.001);
  EXPECT_LT(w.car.chassis.velocity_m_per_s.norm(), 0.01);
}

TEST(BodyContact, CarDroppedFlatFromTwoMetresIsStoppedByItsBody) {
  const Track track = Track::flat_ground();
  World w = make_world(track, testing::default_physics());
  w.car = car_at_rest(w.params, track, Vec3(0, 0, 0), 0);
  w.car.chassis.position_m.z() += 2.0;
  TickInputs in;
  TickReport rep;
  double least = 1e9;
  double min_vz = 0, max_vz_after = 0;
  for (int tick = 0; tick < 4000; ++tick) {
    step_world(w, track, in, rep);
    least = std::min(least, testing::min_corner_clearance_m(w, track));
    min_vz = std::min(min_vz, w.car.chassis.velocity_m_per_s.z());
    if (min_vz < -5) max_vz_after = std::max(max_vz_after, w.car.chassis.velocity_m_per_s.z());
  }
  // Impact at sqrt(2 g 2) = 6.3 m/s: the suspension stops cannot absorb it in the body's
  // clearance, the body touches; it must not sink more than a few centimetres.
  EXPECT_LT(min_vz, -6.0);
  EXPECT_GT(least, -0.05) << "the body went " << -least << " m into the ground";
  EXPECT_TRUE(testing::finite_state(w));
  EXPECT_LT(w.car.chassis.velocity_m_per_s.norm(), 0.05);
  EXPECT_LT(max_vz_after, 0.3 * 6.3) << "bounced back up";
}

TEST(BodyContact, CrestThatBottomsTheCarOutScrapesTheBodyButNeverPassesThrough) {
  // A 0.45 m tall, 3 m long cosine crest is taller than the body's clearance (~0.13 m) plus the
  // suspension travel, so the underside hits it.
  const Track track = plane_with_bump(0.45, 3.0);
  for (double speed : {4.0, 8.0}) {
    World w = testing::moving_car(track, 22, 0, 0, speed);  // crest from x = 30 to 33
    TickInputs in;
    TickReport rep;
    double least = 1e9;
    bool touched = false;
    for (int tick = 0; tick < 6000; ++tick) {
      step_world(w, track, in, rep);
      ASSERT_TRUE(testing::finite_state(w)) << speed;
      least = std::min(least, testing::min_corner_clearance_m(w, track));
      // The body's bottom middle points are contact points too: check them.
      const Vec3 h = w.params.body.half_extents_m;
      for (double y : {-h.y(), h.y()}) {
        const Vec3 p = w.car.chassis.position_m + w.car.chassis.orientation * Vec3(0, y, -h.z());
        const double d = track.project(p).signed_distance_m;
        least = std::min(least, d);
      }
      touched = touched || least < 0.005;
    }
    EXPECT_TRUE(touched) << "the crest never reached the body at " << speed << " m/s";
    EXPECT_GT(least, -0.05) << "at " << speed << " m/s the body went " << -least << " m into the crest";
  }
}

TEST(BodyContact, NoBodyForceOnANormallySittingCar) {
  const Track track = Track::flat_ground();
  World w = make_world(track, testing::default_physics());
  BodyContactFrame frame;
  prepare_body_contact(w.car, w.params, track, 0.001, frame);
  Vec3 f(0, 0, 0), t(0, 0, 0);
  body_ground_forces(frame, w.car.chassis.position_m, w.car.chassis.orientation.toRotationMatrix(),
                     w.car.chassis.velocity_m_per_s, w.car.chassis.angular_velocity_rad_per_s, f, t);
  EXPECT_EQ(f.norm(), 0.0);
  EXPECT_EQ(t.norm(), 0.0);
}

TEST(BodyContact, BottomPressedInPushesOutAlongTheNormalWithTheStiffness) {
  // The level body 1 cm into the plane, at rest: each bottom point gives F = k p = 1e7 * 0.01
  // = 100 kN straight up, and the points are symmetric about the centre of mass.
  const Track track = Track::flat_ground();
  PhysicsParams p = testing::default_physics();
  CarState car;
  const Vec3 h = p.body.half_extents_m;
  car.chassis.position_m = Vec3(0, 0, h.z() - 0.01);
  BodyContactFrame frame;
  prepare_body_contact(car, p, track, 0.001, frame);
  Vec3 f(0, 0, 0), t(0, 0, 0);
  body_ground_forces(frame, car.chassis.position_m, Mat3::Identity(), Vec3::Zero(), Vec3::Zero(), f, t);
  // All six bottom points are 1 cm in: 6 * 1e7 * 0.01 = 600 kN, no torque by symmetry.
  EXPECT_NEAR(f.z(), 6 * 1e7 * 0.01, 1e-6);
  EXPECT_NEAR(f.head<2>().norm(), 0.0, 1e-9);
  EXPECT_NEAR(t.norm(), 0.0, 1e-6);
}

}  // namespace
}  // namespace tunesim
