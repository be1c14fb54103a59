// Driving off every edge of the gym circuit: the car leaves the road, runs onto the shoulder,
// the embankment or the flat ground, and comes to rest there. The contact search converges on
// every wheel every tick, nothing becomes non-finite, and the body never sinks into the world.
#include <cmath>
#include <cstdio>

#include "world_test_support.hpp"

namespace tunesim {
namespace {

constexpr double kDeg = kPi / 180;

struct Edge {
  const char* name;
  double u_m;   // where the car starts, along the centreline
  double side;  // +1 drive off the left edge, -1 the right
  bool uphill;  // the world beyond rises (the sunk inside of the banked hairpin)
};

// Gym circuit segments (data/tracks/gym.toml): main straight 0-150, banked hairpin 150-338.5
// (left turn: outside = right, raised; inside = left, sunk), back straight 338.5-488.5 (wall on
// the right, bollards on the left at u 380, 420, 460), 30 m arc 488.5-535.6, straight 535.6-595.6,
// 30 m arc 595.6-642.8 (left turns: infield on the left).
const Edge kEdges[] = {
    {"main straight, left", 90, +1, false},        {"main straight, right", 90, -1, false},
    {"hairpin, raised outside", 235, -1, false},   {"hairpin, sunk inside", 235, +1, true},
    {"back straight, left", 345, +1, false},       {"first 30 m arc, infield", 495, +1, false},
    {"first 30 m arc, outside", 495, -1, false},   {"short straight, left", 560, +1, false},
    {"short straight, right", 560, -1, false},     {"second 30 m arc, infield", 600, +1, false},
    {"second 30 m arc, outside", 600, -1, false},
};

struct Outcome {
  bool finite = true;
  bool at_rest = false;
  double rest_time_s = 0;
  double min_clearance_m = 1e9;  // body corners to the world
  uint32_t newton_failures = 0;
  uint32_t max_iterations = 0;
  SurfacePiece final_piece = SurfacePiece::Road;
  double final_speed_m_per_s = 0;
  double final_slope_deg = 0;  // of the world under the car at the end
  double final_height_above_world_m = 0;  // CoM above the world at the end
};

// Coasts (no throttle, no brake) until the car's centre is past the road edge (or for 4 s at
// most), then brakes fully.
Outcome drive_off(const Track& track, const Edge& e, double speed, double angle_rad) {
  World w = testing::moving_car(track, e.u_m, e.side * 5.0, e.side * angle_rad, speed);
  TickInputs in;
  TickReport rep;
  Outcome o;
  int still_ticks = 0;
  bool braking = false;
  for (int tick = 0; tick < 25000; ++tick) {
    braking = braking || tick >= 4000 || track.project(w.car.chassis.position_m).piece != SurfacePiece::Road;
    in.values.brake = braking ? 1.0 : 0.0;
    rep.events.clear();
    step_world(w, track, in, rep);
    if (!testing::finite_state(w)) { o.finite = false; return o; }
    if (tick % 5 == 0) o.min_clearance_m = std::min(o.min_clearance_m, testing::min_corner_clearance_m(w, track));
    const bool still = w.car.chassis.velocity_m_per_s.norm() < 0.1 && w.car.chassis.angular_velocity_rad_per_s.norm() < 0.1;
    still_ticks = still ? still_ticks + 1 : 0;
    if (still_ticks >= 500) {
      o.at_rest = true;
      o.rest_time_s = tick * w.params.tick_dt_s;
      break;
    }
  }
  o.newton_failures = w.car.counters.newton_failures;
  o.max_iterations = w.car.counters.max_newton_iterations;
  const ClosestPoint end = track.project(w.car.chassis.position_m);
  o.final_piece = end.piece;
  o.final_speed_m_per_s = w.car.chassis.velocity_m_per_s.norm();
  o.final_slope_deg = std::acos(std::min(1.0, end.normal.z())) / kDeg;
  o.final_height_above_world_m = end.signed_distance_m;
  return o;
}

TEST(OffTrack, DrivingOffEveryEdgeEndsAtRestOnTheWorld) {
  const Track track = testing::load_track("gym.toml");
  uint32_t worst = 0;
  for (const Edge& e : kEdges)
    for (double speed : {10.0, 30.0})
      for (double angle_deg : {20.0, 60.0}) {
        const Outcome o = drive_off(track, e, speed, angle_deg * kDeg);
        const std::string what = std::string(e.name) + " at " + std::to_string(speed) + " m/s, " + std::to_string(angle_deg) + " deg";
        ASSERT_TRUE(o.finite) << what;
        EXPECT_EQ(o.newton_failures, 0u) << what;
        // At rest on level ground; on a slope (the 25-degree bank, the 27-degree embankment) at
        // least not sliding away here, the strict rest test on the slopes is
        // OffTrack.BrakedCarComesToRestOnASlope below.
        if (o.final_slope_deg < 5) {
          EXPECT_TRUE(o.at_rest) << what << ": not at rest within 25 s";
        } else {
          EXPECT_LT(o.final_speed_m_per_s, 0.5) << what << ": sliding on a " << o.final_slope_deg << " degree slope";
        }
        // Body corners never more than a few centimetres inside the world. The worst case is
        // nose first into the hairpin's inside cut at 30 m/s: ~12 m/s into the 27-degree slope,
        // which the body's 75,000 N s/m per corner stops in ~6 cm (body_contact.hpp).
        EXPECT_GT(o.min_clearance_m, -0.08) << what;
        // Resting on its wheels: the centre of mass between 0.2 and 1.0 m above the world.
        EXPECT_GT(o.final_height_above_world_m, 0.2) << what;
        EXPECT_LT(o.final_height_above_world_m, 1.0) << what;
        // Off a level or falling edge the car ends beyond the road: on the ground or the fill.
        if (!e.uphill) {
          EXPECT_NE(o.final_piece, SurfacePiece::Road) << what;
        }
        worst = std::max(worst, o.max_iterations);
        std::printf("%-28s %4.0f m/s %3.0f deg: %s %5.2f s, piece %d (slope %4.1f deg, %.3f m/s), least body clearance %+.3f m, %u iterations\n",
                    e.name, speed, angle_deg, o.at_rest ? "rest after" : "moving at", o.rest_time_s, static_cast<int>(o.final_piece),
                    o.final_slope_deg, o.final_speed_m_per_s, o.min_clearance_m, o.max_iterations);
      }
  EXPECT_LE(worst, 10u);
}

// Grip at rest (issue 9): a car that left the hairpin at 10 m/s and 20 degrees and braked ends on
// the embankment (raised outside) or the bank (sunk inside); with mu = 1.1 both slopes hold it
// (tan 27 = 0.51 < mu), so it must stop (speed < 0.1 m/s held for 0.5 s) within 25 s.
TEST(OffTrack, BrakedCarComesToRestOnASlope) {
  const Track track = testing::load_track("gym.toml");
  for (int k : {2, 3}) {
    const Outcome o = drive_off(track, kEdges[k], 10.0, 20.0 * kDeg);
    EXPECT_TRUE(o.at_rest) << kEdges[k].name << ": still moving at " << o.final_speed_m_per_s << " m/s";
  }
}

}  // namespace
}  // namespace tunesim
