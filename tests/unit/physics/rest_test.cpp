// Grip at rest: a braked car holds on any slope its tyres can hold (mu cos(theta) > sin(theta)),
// slides on one they cannot, and a braked wheel really stops.
#include <cmath>

#include "physics_test_support.hpp"
#include "sim_server/physics/car_physics.hpp"

namespace tunesim {
namespace {

// A circle of radius 100 m banked uniformly by bank_deg (no transition): locally a plane tilted
// by bank_deg, raised towards the outside (the right of the direction of travel).
Track uniform_bank(double bank_deg) {
  TrackDescription d;
  d.name = "uniform_bank";
  TrackSegment arc;
  arc.kind = TrackSegment::Kind::Arc;
  arc.radius_m = 100;
  arc.length_m = 2 * kPi * 100;
  arc.turn_sign = 1;
  arc.bank_rad = bank_deg * kPi / 180;
  arc.bank_transition_m = 0;
  d.segments = {arc};
  return Track(d);
}

// The body first settles on its springs: on a slope the weight's component along it transfers
// load to the downhill wheels (like a_y = g sin(theta) in a turn), so the body rolls or pitches
// and its centre of mass moves by h * angle (a few cm with the default springs) without any tyre
// slipping. Creep is measured after that first second, over the next `seconds`.
struct Parked {
  double settle_displacement_m = 0;  // during the first second, from where car_at_rest put it
  double max_displacement_m = 0;  // after it, from where the car was at 1 s
  double creep_m_per_s = 0;       // mean speed over the last second
  double max_spin_rad_per_s = 0;  // at the end
};

Parked park(const Track& track, const PhysicsParams& p, double u_m, double heading_offset_rad, double seconds) {
  World w = make_world(track, p);
  const CentrelineSample c = track.centreline(u_m);
  w.car = car_at_rest(p, track, track.surface(u_m, 0).position_m, c.heading_rad + heading_offset_rad);
  const Vec3 placed = w.car.chassis.position_m;
  TickInputs in;
  in.values.brake = 1;
  TickReport rep;
  Parked r;
  for (int tick = 0; tick < 1000; ++tick) {
    step_world(w, track, in, rep);
    r.settle_displacement_m = std::max(r.settle_displacement_m, (w.car.chassis.position_m - placed).norm());
  }
  const Vec3 start = w.car.chassis.position_m;
  const int ticks = static_cast<int>(seconds * 1000);
  Vec3 one_second_before = start;
  for (int tick = 0; tick < ticks; ++tick) {
    if (tick == ticks - 1000) one_second_before = w.car.chassis.position_m;
    step_world(w, track, in, rep);
    r.max_displacement_m = std::max(r.max_displacement_m, (w.car.chassis.position_m - start).norm());
  }
  r.creep_m_per_s = (w.car.chassis.position_m - one_second_before).norm() / 1.0;
  for (const WheelState& wh : w.car.wheels) r.max_spin_rad_per_s = std::max(r.max_spin_rad_per_s, std::abs(wh.spin_rad_per_s));
  return r;
}

// Mid-hairpin on the gym circuit's 25 degree bank: tan 25 = 0.47 < mu = 1.1, so it holds.
TEST(Rest, BrakedCarHoldsOnTheGymBank) {
  const Track track = testing::load_track("gym.toml");
  double u = 0, u_mid = -1;
  for (const auto& seg : track.description().segments) {
    if (seg.kind == TrackSegment::Kind::Arc && seg.bank_rad > 0) { u_mid = u + seg.length_m / 2; break; }
    u += seg.length_m;
  }
  ASSERT_GE(u_mid, 0);
  EXPECT_NEAR(std::abs(track.centreline(u_mid).bank_rad) * 180 / kPi, 25, 0.5);
  const Parked r = park(track, testing::default_physics(), u_mid, 0, 10);
  EXPECT_LT(r.settle_displacement_m, 0.05) << "placing the car on the bank must not make it jump";
  EXPECT_LT(r.max_displacement_m, 0.01) << "the car moved on the bank (it used to creep at 5 cm/s)";
  EXPECT_LT(r.creep_m_per_s, 0.001);
  EXPECT_LT(r.max_spin_rad_per_s, 1e-3) << "a locked wheel must not turn";
}

// 10 degree slope: along it (the tread holds sideways) and facing uphill (the brakes hold).
TEST(Rest, BrakedCarHoldsOnATenDegreeSlopeAlongAndAcross) {
  const Track track = uniform_bank(10);
  for (double heading_offset : {0.0, -kPi / 2}) {
    const Parked r = park(track, testing::default_physics(), 150, heading_offset, 10);
    EXPECT_LT(r.max_displacement_m, 0.01) << "heading offset " << heading_offset;
    EXPECT_LT(r.creep_m_per_s, 0.001) << "heading offset " << heading_offset;
    EXPECT_LT(r.max_spin_rad_per_s, 1e-3) << "heading offset " << heading_offset;
  }
}

// tan 25 = 0.466 > mu = 0.4: the friction circle cannot hold the weight's component along the
// slope, g (sin 25 - mu cos 25) = 9.81 (0.4226 - 0.3625) = 0.59 m/s^2, about 2.6 m in 3 s.
TEST(Rest, CarSlidesDownASlopeSteeperThanTheTyresCanHold) {
  const Track track = uniform_bank(25);
  DesignerParams d = default_designer_params();
  d.tyre.friction_coefficient = 0.4;
  const Parked r = park(track, testing::solved(d), 150, 0, 3);
  EXPECT_GT(r.max_displacement_m, 1.0);
}

// Rolling at 5 m/s on flat ground, full brakes: the car stops and every wheel's spin is zero
// (it used to keep turning at ~2 rad/s against the tyre).
TEST(Rest, BrakedWheelStops) {
  const Track ground = Track::flat_ground();
  const PhysicsParams p = testing::default_physics();
  World w = make_world(ground, p);
  w.car.chassis.velocity_m_per_s = Vec3(5, 0, 0);
  for (auto& wheel : w.car.wheels) wheel.spin_rad_per_s = 5 / p.tyre.radius_m;
  TickInputs in;
  in.values.brake = 1;
  TickReport rep;
  for (int i = 0; i < 4000; ++i) step_world(w, ground, in, rep);
  EXPECT_LT(w.car.chassis.velocity_m_per_s.norm(), 1e-3);
  for (int i = 0; i < kWheelCount; ++i) EXPECT_LT(std::abs(w.car.wheels[i].spin_rad_per_s), 1e-3) << "wheel " << i;
}

// car_at_rest on the bank: body z along the surface normal (it used to be placed upright and
// jump 3.4 m sideways). After 2 s untouched the car has only settled on its springs (the centre
// of mass moves a few cm as the body rolls towards the downhill side), and the mean suspension
// length is the static one for the load along the normal: the springs carry M g cos(25) / 4, so
// they sit longer than on flat ground by M g (1 - cos 25) / (4 k) = 1200 * 9.81 * 0.0937 /
// (4 * 14,715) = 1.87 cm: 0.3187 m. The body also rolls by about (0.384 - 0.268) / 1.6 = 0.07 rad
// towards the downhill side, so the suspension axis leans and the tyres' lateral forces (together
// M g sin 25 = 4,975 N) get a component along it, 4,975 * 0.07 = 350 N, which lifts each strut by
// 350 / (4 * 14,715) = 6 mm more: 0.3246 m.
TEST(Rest, CarAtRestSitsOnTheBankNormal) {
  const Track track = uniform_bank(25);
  const PhysicsParams p = testing::default_physics();
  World w = make_world(track, p);
  const double u = 150;
  const SurfaceSample s = track.surface(u, 0);
  w.car = car_at_rest(p, track, s.position_m, track.centreline(u).heading_rad);
  const Vec3 up = w.car.chassis.orientation * Vec3::UnitZ();
  EXPECT_GT(up.dot(s.normal), std::cos(0.5 * kPi / 180));
  const Vec3 start = w.car.chassis.position_m;
  TickInputs in;
  TickReport rep;
  for (int i = 0; i < 2000; ++i) step_world(w, track, in, rep);
  EXPECT_LT((w.car.chassis.position_m - start).norm(), 0.05);
  double mean_length = 0;
  for (const WheelState& wh : w.car.wheels) mean_length += 0.25 * wh.suspension_length_m;
  EXPECT_NEAR(mean_length, 0.3246, 0.003);
}

}  // namespace
}  // namespace tunesim
