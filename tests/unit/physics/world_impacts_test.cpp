// Seed bug 3 (unrealistic bounces off surfaces and blockers), measured on the whole car:
// - into the gym's wall at 5, 10, 20 m/s, square on and at 30 degrees, and into a bollard: the
//   rebound normal speed is at most 0.3 of the impact normal speed, the energy never rises
//   while in contact, and the chassis is never thrown up (vertical speed below 1 m/s). A penalty
//   contact stores energy in its spring while loading and gives part of it back while unloading,
//   so "never rises" is checked on the kinetic energy plus what the blocker spring (k p^2 / 2,
//   k = 1e6 N/m per touching point), the suspension springs and the tyres hold; the kinetic
//   energy alone is reported (and may rise by what the blocker spring gives back);
// - over a 10 cm bump at 10, 20, 30 m/s with no input, the total mechanical energy (kinetic
//   incl. rotation and wheels + gravity + springs + tyre penetration) never rises by more than
//   1 % of the start value: nothing in the contact or the suspension creates energy.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "world_test_support.hpp"

namespace tunesim {
namespace {

constexpr double kDeg = kPi / 180;

// Elastic energy held by the blocker contact: the box corners behind a wall piece, or the
// bollard axis inside the box footprint (as in blocker_force: k = 1e6 N/m).
double blocker_spring_energy_j(const World& w, const Track& track) {
  constexpr double k = 1e6;
  const Vec3 h = w.params.body.half_extents_m;
  double e = 0;
  for (const WallPiece& wp : track.wall_pieces())
    for (int c = 0; c < 8; ++c) {
      const Vec3 b((c & 1) ? h.x() : -h.x(), (c & 2) ? h.y() : -h.y(), (c & 4) ? h.z() : -h.z());
      const Vec3 p = w.car.chassis.position_m + w.car.chassis.orientation * b;
      const Vec3 ab = wp.b_m - wp.a_m, ap = p - wp.a_m;
      const double t = (ap.x() * ab.x() + ap.y() * ab.y()) / (ab.x() * ab.x() + ab.y() * ab.y());
      const double pen = -(ap.x() * wp.normal_xy.x() + ap.y() * wp.normal_xy.y());
      if (t >= 0 && t <= 1 && pen > 0 && pen <= 1.0) e += 0.5 * k * pen * pen;
    }
  for (const Bollard& bo : track.bollards()) {
    const Vec3 rel = w.car.chassis.orientation.inverse() * (bo.position_m - w.car.chassis.position_m);
    // The contact point is the closest point q of the box's mid-height footprint (body frame) and
    // p the horizontal (world) distance from q to the axis, as blockers.cpp defines it. Measured in
    // the body's xy plane instead, a pitch of the braking car tilts that plane and mixes the
    // axis' height relative to the centre of mass into p: at the 10 m/s hit's turning point that
    // error rose by ~2 J a tick while the kinetic energy rose too (a false 3.6 J "gain").
    const double qx = std::clamp(rel.x(), -h.x(), h.x()), qy = std::clamp(rel.y(), -h.y(), h.y());
    const Vec3 q = w.car.chassis.position_m + w.car.chassis.orientation * Vec3(qx, qy, 0);
    const double dist = std::hypot(q.x() - bo.position_m.x(), q.y() - bo.position_m.y());
    // With the axis inside the footprint the contact pushes out through the nearest edge with
    // p = radius + the distance to that edge (continuous with radius - dist at the edge).
    const bool inside = std::abs(rel.x()) <= h.x() && std::abs(rel.y()) <= h.y();
    const double pen = inside ? bo.radius_m + std::min(h.x() - std::abs(rel.x()), h.y() - std::abs(rel.y()))
                              : bo.radius_m - dist;
    if (pen > 0) e += 0.5 * k * pen * pen;
  }
  return e;
}

struct Impact {
  bool hit = false;
  double impact_normal_speed = 0;   // towards the blocker at first contact
  double rebound_normal_speed = 0;  // away from it, largest after first contact
  double ke_rise_j = 0;             // largest tick-to-tick kinetic energy rise while in contact
  double energy_rise_j = 0;         // the same for kinetic + blocker spring + suspension + tyres
  double ke_at_hit_j = 0;
  double max_abs_vz = 0;
};

// n: the blocker's outward normal (horizontal), pointing towards where the car comes from.
Impact run_impact(const Track& track, World w, const Vec3& n) {
  TickInputs in;
  TickReport rep;
  Impact r;
  double ke_prev = testing::kinetic_energy_j(w);
  double e_prev = testing::mechanical_energy_j(w) + blocker_spring_energy_j(w, track);
  for (int tick = 0; tick < 4000; ++tick) {
    const double vn_before = w.car.chassis.velocity_m_per_s.dot(n);
    step_world(w, track, in, rep);
    const double ke = testing::kinetic_energy_j(w);
    const double e = testing::mechanical_energy_j(w) + blocker_spring_energy_j(w, track);
    if (w.car.counters.blocker_contact) {
      if (!r.hit) { r.hit = true; r.ke_at_hit_j = ke_prev; }
      r.ke_rise_j = std::max(r.ke_rise_j, ke - ke_prev);
      r.energy_rise_j = std::max(r.energy_rise_j, e - e_prev);
    }
    e_prev = e;
    // The first contact tick already brakes within its RK4 stages: take the approach speed from
    // the ticks before it.
    if (!r.hit) r.impact_normal_speed = std::max(r.impact_normal_speed, -vn_before);
    if (r.hit) r.rebound_normal_speed = std::max(r.rebound_normal_speed, w.car.chassis.velocity_m_per_s.dot(n));
    r.max_abs_vz = std::max(r.max_abs_vz, std::abs(w.car.chassis.velocity_m_per_s.z()));
    ke_prev = ke;
  }
  return r;
}

TEST(Impacts, WallHitsBarelyBounceAndNeverGainEnergy) {
  const Track track = testing::load_track("gym.toml");
  // The wall runs along the back straight (u 345..480) at v = -7.5 (right of the direction of
  // travel); its normal faces the centre line, i.e. the left normal N of the straight.
  const CentrelineSample c = track.centreline(410);
  const Vec3 n(-std::sin(c.heading_rad), std::cos(c.heading_rad), 0);
  for (double speed : {5.0, 10.0, 20.0})
    for (double angle_deg : {90.0, 30.0}) {
      // Centre 5 m from the wall, heading towards it at angle_deg to the wall.
      World w = testing::moving_car(track, 410, -2.5, -angle_deg * kDeg, speed);
      const Impact r = run_impact(track, w, n);
      const std::string what = std::to_string(speed) + " m/s at " + std::to_string(angle_deg) + " deg";
      ASSERT_TRUE(r.hit) << what;
      EXPECT_NEAR(r.impact_normal_speed, speed * std::sin(angle_deg * kDeg), 0.1 * speed) << what;
      EXPECT_LE(r.rebound_normal_speed, 0.3 * r.impact_normal_speed) << what;
      EXPECT_LE(r.energy_rise_j, 1e-6 * r.ke_at_hit_j + 1.0) << what << ": energy rose during the contact";
      EXPECT_LT(r.max_abs_vz, 1.0) << what;
      std::printf("wall %s: impact %.2f m/s, rebound %.2f m/s, KE rise/tick %.1f J, energy rise/tick %.2f J, |vz| %.2f m/s\n",
                  what.c_str(), r.impact_normal_speed, r.rebound_normal_speed, r.ke_rise_j, r.energy_rise_j, r.max_abs_vz);
    }
}

TEST(Impacts, BollardHitBarelyBouncesAndNeverGainsEnergy) {
  const Track track = testing::load_track("gym.toml");
  const Bollard& b = track.bollards().front();
  const CentrelineSample c = track.centreline(b.u_m - 10);
  const Vec3 n(-std::cos(c.heading_rad), -std::sin(c.heading_rad), 0);  // the car comes along +T
  for (double speed : {5.0, 10.0}) {
    World w = testing::moving_car(track, b.u_m - 10, b.v_m, 0, speed);
    const Impact r = run_impact(track, w, n);
    ASSERT_TRUE(r.hit) << speed;
    EXPECT_LE(r.rebound_normal_speed, 0.3 * r.impact_normal_speed) << speed;
    EXPECT_LE(r.energy_rise_j, 1e-6 * r.ke_at_hit_j + 1.0) << speed;
    EXPECT_LT(r.max_abs_vz, 1.0) << speed;
    std::printf("bollard %.0f m/s: impact %.2f m/s, rebound %.2f m/s, KE rise/tick %.1f J, energy rise/tick %.2f J, |vz| %.2f m/s\n",
                speed, r.impact_normal_speed, r.rebound_normal_speed, r.ke_rise_j, r.energy_rise_j, r.max_abs_vz);
  }
}

TEST(Impacts, CoastingOverABumpNeverCreatesEnergy) {
  TrackDescription d;
  d.name = "bump";
  d.flat_plane = true;
  d.half_width_m = 1000;
  d.bumps.push_back({40.0, 4.0, 0.10});
  const Track track(d);
  for (double speed : {10.0, 20.0, 30.0}) {
    World w = testing::moving_car(track, 0, 0, 0, speed);
    TickInputs in;
    TickReport rep;
    const double e0 = testing::mechanical_energy_j(w);
    double least = e0, rise = 0;
    for (int tick = 0; tick < static_cast<int>(1000 * 80.0 / speed); ++tick) {
      step_world(w, track, in, rep);
      const double e = testing::mechanical_energy_j(w);
      rise = std::max(rise, e - least);
      least = std::min(least, e);
    }
    EXPECT_GT(w.car.chassis.position_m.x(), 50.0) << "never crossed the bump at " << speed;
    EXPECT_LE(rise, 0.01 * e0) << "energy rose by " << rise << " J of " << e0 << " J at " << speed << " m/s";
  }
}

}  // namespace
}  // namespace tunesim
