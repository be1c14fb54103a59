// The seed's loss-of-grip bug: through the banked turn at its design speed, with the default
// tuning, every wheel stays on the ground for more than 99% of the turn.
#include <cmath>

#include "physics_test_support.hpp"
#include "sim_server/driver/path_follower.hpp"
#include "sim_server/physics/car_physics.hpp"

namespace tunesim {
namespace {

TEST(BankedTurn, WheelsStayGroundedAtDesignSpeed) {
  const Track track = testing::load_track("gym.toml");
  // The banked arc: the segment with a bank; its design speed is sqrt(g R tan(bank)).
  double u_start = 0, radius = 0, bank = 0, length = 0;
  {
    double u = 0;
    for (const auto& seg : track.description().segments) {
      if (seg.kind == TrackSegment::Kind::Arc && seg.bank_rad > 0) { u_start = u; radius = seg.radius_m; bank = seg.bank_rad; length = seg.length_m; break; }
      u += seg.length_m;
    }
  }
  ASSERT_GT(bank, 0) << "gym circuit has no banked turn";
  const double design_speed = std::sqrt(9.81 * radius * std::tan(bank));

  World w = make_world(track, testing::default_physics());
  // Start 60 m before the turn at the design speed.
  const CentrelineSample c = track.centreline(u_start - 60);
  const Vec3 ground = track.surface(u_start - 60, 0).position_m;
  w.car = car_at_rest(w.params, track, ground, c.heading_rad);
  const Vec3 fwd(std::cos(c.heading_rad), std::sin(c.heading_rad), 0);
  w.car.chassis.velocity_m_per_s = design_speed * fwd;
  for (auto& wheel : w.car.wheels) wheel.spin_rad_per_s = design_speed / w.params.tyre.radius_m;

  DriverSettings settings;
  settings.max_speed_m_per_s = design_speed;
  settings.max_lateral_accel_m_per_s2 = 100;  // hold the design speed through the turn
  PathFollower driver(track, settings);
  TickInputs in;
  TickReport rep;
  int in_turn = 0, airborne[kWheelCount] = {0, 0, 0, 0};
  double min_speed = 1e9, max_speed = 0;
  for (int tick = 0; tick < 40000; ++tick) {
    in.values = driver.drive(observe(w.car));
    step_world(w, track, in, rep);
    const double u = track.closest_point(w.car.chassis.position_m, w.car.wheels[0].contact_u_m, 0).u_m;
    if (u > u_start && u < u_start + length) {
      ++in_turn;
      for (int i = 0; i < kWheelCount; ++i) airborne[i] += !w.car.wheels[i].in_contact;
      const double v = w.car.chassis.velocity_m_per_s.norm();
      min_speed = std::min(min_speed, v);
      max_speed = std::max(max_speed, v);
    } else if (in_turn > 0) {
      break;
    }
  }
  ASSERT_GT(in_turn, 5000) << "the car never drove through the turn";
  EXPECT_NEAR(min_speed, design_speed, 0.15 * design_speed);
  EXPECT_NEAR(max_speed, design_speed, 0.15 * design_speed);
  for (int i = 0; i < kWheelCount; ++i)
    EXPECT_LT(airborne[i], in_turn / 100) << "wheel " << i << " airborne " << airborne[i] << " of " << in_turn << " ticks";
}

}  // namespace
}  // namespace tunesim
