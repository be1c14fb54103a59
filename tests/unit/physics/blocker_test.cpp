// Blockers: the car hits bollards and walls, is stopped or deflected, and never passes through.
#include <cmath>

#include "physics_test_support.hpp"
#include "sim_server/physics/car_physics.hpp"

namespace tunesim {
namespace {

struct HitResult {
  bool hit_reported = false;
  double min_clearance_m = 1e9;  // bollard axis to box footprint; < 0 would mean inside the car
  double final_speed_m_per_s = 0;
};

// Drives straight at the first bollard of the gym circuit from 15 m away at speed_m_per_s.
HitResult drive_into_bollard(double speed_m_per_s) {
  const Track track = testing::load_track("gym.toml");
  const Bollard& b = track.bollards().front();
  World w = make_world(track, testing::default_physics());
  const CentrelineSample c = track.centreline(b.u_m - 15);
  const Vec3 start = track.surface(b.u_m - 15, b.v_m).position_m;
  w.car = car_at_rest(w.params, track, start, c.heading_rad);
  const Vec3 fwd(std::cos(c.heading_rad), std::sin(c.heading_rad), 0);
  w.car.chassis.velocity_m_per_s = speed_m_per_s * fwd;
  for (auto& wheel : w.car.wheels) wheel.spin_rad_per_s = speed_m_per_s / w.params.tyre.radius_m;
  TickInputs in;
  TickReport rep;
  HitResult r;
  const Vec3 h = w.params.body.half_extents_m;
  for (int tick = 0; tick < 5000; ++tick) {
    step_world(w, track, in, rep);
    for (const SimEvent& e : rep.events) r.hit_reported = r.hit_reported || e.kind == SimEventKind::BlockerHit;
    const Vec3 rel = w.car.chassis.orientation.inverse() * (b.position_m - w.car.chassis.position_m);
    const double out_x = std::abs(rel.x()) - h.x(), out_y = std::abs(rel.y()) - h.y();
    const double clearance = (out_x > 0 || out_y > 0) ? std::hypot(std::max(out_x, 0.0), std::max(out_y, 0.0))
                                                      : -std::min(-out_x, -out_y);
    r.min_clearance_m = std::min(r.min_clearance_m, clearance);
  }
  r.final_speed_m_per_s = w.car.chassis.velocity_m_per_s.norm();
  return r;
}

TEST(Blockers, SlowHitOnABollardIsReportedAndStopsTheCarOutsideIt) {
  const HitResult r = drive_into_bollard(5.0);
  EXPECT_TRUE(r.hit_reported);
  EXPECT_GT(r.min_clearance_m, -0.3) << "the bollard went deep into the car";
  EXPECT_LT(r.final_speed_m_per_s, 2.5);
}

TEST(Blockers, FastHitOnABollardNeverPassesThroughTheCar) {
  for (double speed : {15.0, 25.0}) {
    const HitResult r = drive_into_bollard(speed);
    EXPECT_TRUE(r.hit_reported) << speed;
    EXPECT_GT(r.min_clearance_m, -1.0) << "at " << speed << " m/s the bollard axis went " << -r.min_clearance_m << " m into the car";
  }
}

}  // namespace
}  // namespace tunesim
