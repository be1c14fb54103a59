// The seed's loss-of-grip bug (bug 2): through the banked hairpin, steered by the path follower
// at a fixed multiple of the bank's design speed, every wheel stays on the ground and keeps grip.
//
// First principles for the gym hairpin (R = 60 m, bank 25 deg, mu = 1.1):
//   design speed (no lateral tyre force):  v_d^2 = g R tan(theta)            -> v_d = 16.6 m/s
//   friction-limited speed:  v_max^2 = g R (sin + mu cos) / (cos - mu sin)  -> v_max = 43.5 m/s
// so 0.7, 1.0, 1.5 and 2.0 x v_d (11.6 .. 33.2 m/s) are all below 0.8 v_max = 34.8 m/s: none of
// them may lose grip, and none may lift a wheel for more than 1 % of the turn's ticks. At 2.0 x
// the tyres carry v^2/R cos - g sin = 12.4 m/s^2 in the road plane against a normal
// 16.6 m/s^2, a friction use of 0.75 of the car's average mu: well inside the limit.
//
// Two ways in:
// - From the straight, 60 m before the turn, holding the speed through the bank transition
//   (0.7, 1.0, 1.5 x). The transition is part of the 60 m arc, so at its start the curvature is
//   full and the road flat: there v_max = sqrt(mu g R) = 25.4 m/s. 2.0 x (33.2 m/s) is above the
//   limit there, and still above 0.8 of the local limit until the bank has reached ~23 deg
//   (v_max^2 at 20 deg: g R 1.375 / 0.562 -> 37.9 m/s, 0.8 of it 30.3): a car that enters at
//   2.0 x must slide in the transition, as a real one would, and that is not the property here.
// - On the full bank (all four multiples): placed at the start of the full bank on the centre
//   line, moving along it at the speed with the yaw rate v / R, and left to settle for 1 s before
//   counting: it starts from its rest state (1 g along the bank normal) while the turn asks for
//   16.6 m/s^2 at 2.0 x; the ride mode (1.1 Hz, zeta 0.5) decays to exp(-0.5 2 pi 1.1 1 s) = 3 %
//   of that step in 1 s. Then it drives the remaining ~95 m (at 2.0 x) of full bank.
#include <cmath>
#include <ostream>
#include <string>

#include "physics_test_support.hpp"
#include "sim_server/driver/path_follower.hpp"
#include "sim_server/physics/car_physics.hpp"

namespace tunesim {
namespace {

struct Hairpin {
  double u_start = 0, radius = 0, bank = 0, length = 0;
};

Hairpin find_banked_arc(const Track& track) {
  Hairpin h;
  double u = 0;
  for (const auto& seg : track.description().segments) {
    if (seg.kind == TrackSegment::Kind::Arc && seg.bank_rad > 0) {
      h = {u, seg.radius_m, seg.bank_rad, seg.length_m};
      break;
    }
    u += seg.length_m;
  }
  return h;
}

struct TurnResult {
  int in_turn = 0;
  int airborne[kWheelCount] = {0, 0, 0, 0};
  int sliding[kWheelCount] = {0, 0, 0, 0};
  double min_speed = 1e9, max_speed = 0;
};

enum class Entry { FromStraight, OnFullBank };
constexpr int kSettleTicks = 1000;  // on the full bank: 1 s before counting (see above)

// Drives the turn holding `speed`, starting as `entry` says; counts what happens inside the
// part of the arc at full bank (past the bank transitions).
TurnResult drive_through(const Track& track, const Hairpin& h, double speed, double transition_m, Entry entry) {
  World w = make_world(track, testing::default_physics());
  const double u0 = entry == Entry::FromStraight ? h.u_start - 60 : h.u_start + transition_m;
  const CentrelineSample c = track.centreline(u0);
  w.car = car_at_rest(w.params, track, track.surface(u0, 0).position_m, c.heading_rad);
  const Vec3 fwd(std::cos(c.heading_rad), std::sin(c.heading_rad), 0);
  w.car.chassis.velocity_m_per_s = speed * fwd;
  if (entry == Entry::OnFullBank) w.car.chassis.angular_velocity_rad_per_s = Vec3(0, 0, speed * c.curvature_per_m);
  for (auto& wheel : w.car.wheels) wheel.spin_rad_per_s = speed / w.params.tyre.radius_m;
  const int first_counted_tick = entry == Entry::OnFullBank ? kSettleTicks : 0;

  DriverSettings settings;
  settings.max_speed_m_per_s = speed;
  settings.max_lateral_accel_m_per_s2 = 100;  // hold the chosen speed through the turn
  PathFollower driver(track, settings);
  TickInputs in;
  TickReport rep;
  TurnResult r;
  double u_hint = w.car.wheels[0].contact_u_m;
  const double from = h.u_start + transition_m, to = h.u_start + h.length - transition_m;
  for (int tick = 0; tick < 60000; ++tick) {
    in.values = driver.drive(observe(w.car));
    step_world(w, track, in, rep);
    const ClosestPoint cp = track.closest_point(w.car.chassis.position_m, u_hint, 0);
    u_hint = cp.u_m;
    if (tick < first_counted_tick) continue;
    if (cp.u_m > from && cp.u_m < to) {
      ++r.in_turn;
      for (int i = 0; i < kWheelCount; ++i) {
        r.airborne[i] += !w.car.wheels[i].in_contact;
        r.sliding[i] += w.car.wheels[i].sliding;
      }
      const double v = w.car.chassis.velocity_m_per_s.norm();
      r.min_speed = std::min(r.min_speed, v);
      r.max_speed = std::max(r.max_speed, v);
    } else if (r.in_turn > 0) {
      break;
    }
  }
  return r;
}

struct TurnCase {
  double multiple;  // of the design speed
  Entry entry;
};

void PrintTo(const TurnCase& c, std::ostream* os) {
  *os << c.multiple << " x design speed, " << (c.entry == Entry::FromStraight ? "from the straight" : "on the full bank");
}

class BankedTurn : public ::testing::TestWithParam<TurnCase> {};

TEST_P(BankedTurn, WheelsStayGroundedAndKeepGrip) {
  const Track track = testing::load_track("gym.toml");
  const Hairpin h = find_banked_arc(track);
  ASSERT_GT(h.bank, 0) << "gym circuit has no banked turn";
  const double g = 9.81, mu = testing::default_physics().tyre.friction_coefficient;
  const double design = std::sqrt(g * h.radius * std::tan(h.bank));
  const double s = std::sin(h.bank), co = std::cos(h.bank);
  const double friction_limited = std::sqrt(g * h.radius * (s + mu * co) / (co - mu * s));
  const double speed = GetParam().multiple * design;
  ASSERT_LT(speed, 0.8 * friction_limited) << "the case must lie below 80 % of the grip limit";

  double transition = 0;
  for (const auto& seg : track.description().segments)
    if (seg.kind == TrackSegment::Kind::Arc && seg.bank_rad > 0) transition = seg.bank_transition_m;
  const TurnResult r = drive_through(track, h, speed, transition, GetParam().entry);
  const double settle_m = GetParam().entry == Entry::OnFullBank ? speed * kSettleTicks * 0.001 : 0.0;
  ASSERT_GT(r.in_turn, static_cast<int>(0.5 * (h.length - 2 * transition - settle_m) / speed / 0.001))
      << "the car never drove through the turn";
  EXPECT_NEAR(r.min_speed, speed, 0.1 * speed);
  EXPECT_NEAR(r.max_speed, speed, 0.1 * speed);
  for (int i = 0; i < kWheelCount; ++i) {
    EXPECT_LE(r.airborne[i], r.in_turn / 100)
        << "wheel " << i << " airborne " << r.airborne[i] << " of " << r.in_turn << " ticks at " << speed << " m/s";
    EXPECT_EQ(r.sliding[i], 0)
        << "wheel " << i << " lost grip on " << r.sliding[i] << " of " << r.in_turn << " ticks at " << speed
        << " m/s (grip limit " << friction_limited << " m/s)";
  }
}

std::string case_name(const ::testing::TestParamInfo<TurnCase>& p) {
  return std::string(p.param.entry == Entry::FromStraight ? "FromStraight" : "OnFullBank") + "_x" +
         std::to_string(static_cast<int>(std::lround(p.param.multiple * 10)));
}
INSTANTIATE_TEST_SUITE_P(MultiplesOfDesignSpeed, BankedTurn,
                         ::testing::Values(TurnCase{0.7, Entry::FromStraight}, TurnCase{1.0, Entry::FromStraight},
                                           TurnCase{1.5, Entry::FromStraight}, TurnCase{0.7, Entry::OnFullBank},
                                           TurnCase{1.0, Entry::OnFullBank}, TurnCase{1.5, Entry::OnFullBank},
                                           TurnCase{2.0, Entry::OnFullBank}),
                         case_name);

}  // namespace
}  // namespace tunesim
