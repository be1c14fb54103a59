// Metrics of the shipped manoeuvres against first principles, worked by hand below, for the
// default tuning (data/tunings/default.toml = default_designer_params()).
#include <cmath>

#include "study_test_support.hpp"

namespace tunesim {
namespace {

using testing::default_physics;
using testing::evaluate;
using testing::shipped;

// Sit height: the tuning solver sets the spring so that the idle car's struts stand at the
// designer's grounded_length_m = 0.3 m; settled on flat ground after the drop the mean strut
// length must be that within 1 mm.
TEST(SettleManoeuvre, SitsAtTheGroundedLengthWithin1mm) {
  const auto e = evaluate(shipped("settle"), default_physics());
  EXPECT_LT(std::abs(e.metric("sit_height_error_m")), 1e-3);
  double mean_length = 0;
  for (double L : e.trace.samples.back().suspension_length_m) mean_length += L / 4;
  EXPECT_NEAR(mean_length, 0.3, 1e-3);  // the designer's value, not the code's
  EXPECT_GT(e.metric("settle_time_s"), 0.0);
  EXPECT_LT(e.metric("settle_time_s"), 4.5) << "the body must come within 1 mm before the final window";
}

// Overshoot of the drop against the free response of the quarter car's ride mode.
// Designer formulas (solver.hpp), default tuning: M = 1200 kg, m_w = 10 kg, max_length 0.4 m,
// min_compression_ratio 0.2 -> rest length 0.4 / 0.8 = 0.5 m; grounded 0.3 m;
//   k = M g / (4 (0.5 - 0.3)) = 1200 9.81 / 0.8 = 14715 N/m
//   c = damping_factor 2 sqrt(k M/4) = 0.5 2 sqrt(14715 300) = 2101.1 N s/m   (zeta 0.5 of M/4 on k)
//   tyre k_t = 200000 N/m in series with the strut.
// The wheel (10 kg against 300 kg) is quasi-static in the ride mode: massless between the strut
// (k + c s) and the tyre k_t, the body M/4 sees (k + c s) k_t / (k + k_t + c s), so
//   (M/4) s^2 (k + k_t + c s) + (k + c s) k_t = 0
//   630321 s^3 + 64414500 s^2 + 420214000 s + 2943000000 = 0
//   s^3 + 102.19 s^2 + 666.67 s + 4669.0 = 0.
// Real root -95.73 (f(-95) = +6226, f(-96) = -2284); the rest s^2 + 6.46 s + 48.77 = 0:
// omega_n = 6.984 rad/s (1.11 Hz), zeta = 6.46 / (2 6.984) = 0.4625 (tunesim-tune: "ride (body
// mode) ... damping ratio 0.462"). Released from x0 above rest at rest, the free response
// x0 e^(-zeta w t) (cos w_d t + zeta / sqrt(1 - zeta^2) sin w_d t) has its first undershoot at
// w_d t = pi: overshoot / x0 = exp(-zeta pi / sqrt(1 - zeta^2)) = exp(-1.4530 / 0.8866) = 0.194.
// The designer's zeta 0.5 alone would give 0.163: the tyre's compliance is what lowers it.
TEST(SettleManoeuvre, OvershootMatchesTheRideModeDampingRatio) {
  const double M4 = 300, k = 14715, c = 0.5 * 2 * std::sqrt(14715.0 * 300), kt = 200000;
  // The cubic of the comment, its real root by bisection, then the quadratic's zeta.
  const double a2 = M4 * (k + kt) / (M4 * c), a1 = c * kt / (M4 * c), a0 = k * kt / (M4 * c);
  auto f = [&](double s) { return ((s + a2) * s + a1) * s + a0; };
  double lo = -200, hi = -50;
  for (int i = 0; i < 200; ++i) (f(0.5 * (lo + hi)) > 0 ? hi : lo) = 0.5 * (lo + hi);  // f(-200) < 0 < f(-50)
  const double r = 0.5 * (lo + hi);
  const double b1 = a2 + r, b0 = -a0 / r;  // s^2 + b1 s + b0
  const double zeta = b1 / (2 * std::sqrt(b0));
  EXPECT_NEAR(zeta, 0.4625, 0.002) << "the hand calculation above";
  const double expected = std::exp(-zeta * kPi / std::sqrt(1 - zeta * zeta));

  const auto e = evaluate(shipped("settle"), default_physics());
  EXPECT_NEAR(e.metric("overshoot_fraction"), expected, 0.1 * expected)
      << "overshoot " << e.metric("overshoot_m") << " m of a 0.05 m drop";
  EXPECT_NEAR(e.metric("overshoot_m"), 0.05 * e.metric("overshoot_fraction"), 1e-4);
}

// Braking from 100 km/h: with the wheels locked the tyres slide at mu N, so the deceleration is
// mu g = 1.1 9.81 = 10.79 m/s^2 (plus drag 0.4 v^2 / 1240 kg, at most 0.25 m/s^2), and at a
// constant deceleration a the distance is v0^2 / (2 a) = 27.78^2 / (2 10.79) = 35.8 m. Here a is
// the measured mean deceleration v0 / t_stop; the distance must agree within 3 %.
TEST(BrakingManoeuvre, DistanceIsVSquaredOverTwiceTheMeanDeceleration) {
  const auto e = evaluate(shipped("braking"), default_physics());
  const double v0 = 100 / 3.6, a = e.metric("mean_deceleration_m_per_s2");
  EXPECT_NEAR(e.metric("stopping_distance_m"), v0 * v0 / (2 * a), 0.03 * v0 * v0 / (2 * a));
  EXPECT_NEAR(a, 1.1 * 9.81, 0.05 * 1.1 * 9.81) << "a locked car slides at mu g";
  EXPECT_GT(e.metric("lockup_time_s"), 0.5 * e.metric("stopping_time_s")) << "full brake locks the wheels";
  EXPECT_GT(e.metric("max_pitch_rad"), 0.0);
}

// Launch: the 0-100 km/h time is the first sample at 27.78 m/s, the distance is the integral of
// the speed trace (trapezoids, within 1 %), and no car can beat the all-wheel friction limit
// t >= v / (mu g) = 27.78 / 10.79 = 2.57 s (rear-wheel drive: it must take longer).
TEST(LaunchManoeuvre, ZeroToHundredIsConsistentWithTheSpeedTrace) {
  const auto e = evaluate(shipped("launch"), default_physics());
  const double v100 = 100 / 3.6, t = e.metric("time_0_100_s");
  double first = NAN, integral = 0, prev_v = 0, prev_t = 0;
  for (const TraceSample& s : e.trace.samples) {
    if (std::isnan(first) && s.speed_m_per_s >= v100) first = s.t_s;
    integral += 0.5 * (s.speed_m_per_s + prev_v) * (s.t_s - prev_t);
    prev_v = s.speed_m_per_s;
    prev_t = s.t_s;
  }
  EXPECT_EQ(t, first);
  EXPECT_NEAR(e.trace.samples.back().distance_m, integral, 0.01 * integral);
  EXPECT_GT(t, v100 / (1.1 * 9.81));
  EXPECT_LT(t, 15.0);
  EXPECT_GT(e.metric("wheelspin_time_s"), 0.0) << "full throttle in first gear spins the rear wheels";
}

// Step steer at 20 m/s, 0.05 of 35 deg lock = 0.0305 rad at the wheels: a neutral car turns at
// v delta / L = 20 0.0305 / 2.6 = 0.235 rad/s; the steady yaw rate must be within 10 % of it
// (near-neutral steer at 4.7 m/s^2), rise within a second, and roll to the outside (> 0).
TEST(StepSteerManoeuvre, SteadyYawRateIsTheKinematicOne) {
  const auto e = evaluate(shipped("step_steer"), default_physics());
  const double v = e.trace.samples.back().speed_m_per_s;
  const double kinematic = v * 0.05 * 35 * kPi / 180 / 2.6;
  EXPECT_NEAR(e.metric("steady_yaw_rate_rad_per_s"), kinematic, 0.1 * kinematic);
  EXPECT_GT(e.metric("yaw_rate_rise_time_s"), 0.0);
  EXPECT_LT(e.metric("yaw_rate_rise_time_s"), 1.0);
  EXPECT_GT(e.metric("max_roll_rad"), 0.0);
}

// Banked hairpin at 2.0 x its design speed, on the full bank (banked_turn_test.cpp works out why
// 33.2 m/s is below 0.8 of the friction-limited 43.5 m/s): no wheel airborne for 1 % of the
// counted ticks, no grip loss, every wheel loaded.
TEST(BankedHairpinManoeuvre, HoldsGripAtTwiceTheDesignSpeed) {
  const auto e = evaluate(shipped("banked_hairpin"), default_physics());
  EXPECT_LE(e.metric("airborne_worst_wheel_fraction"), 0.01);
  EXPECT_EQ(e.metric("grip_losses_count"), 0.0);
  EXPECT_GT(e.metric("min_normal_force_n"), 0.0);
  const double design = std::sqrt(9.81 * 60 * std::tan(25 * kPi / 180));  // 16.6 m/s
  EXPECT_NEAR(e.trace.start_speed_m_per_s, 2 * design, 1e-9);
  EXPECT_NEAR(e.metric("min_speed_m_per_s"), 2 * design, 0.1 * 2 * design);
}

// A 10 cm bump at 20 m/s on the default tuning: the wheels leave the road (the bump's crest
// curvature 2 pi^2 h / l^2 = 0.123 /m asks for v^2 0.123 = 49 m/s^2 > g downward), every
// wheel for the same time on each axle (left / right mirror), and the body settles afterwards.
TEST(BumpManoeuvre, WheelsLeaveTheRoadOverTheCrestSymmetrically) {
  const auto e = evaluate(shipped("bump"), default_physics());
  EXPECT_GT(e.metric("airborne_time_front_left_s"), 0.0);
  EXPECT_EQ(e.metric("airborne_time_front_left_s"), e.metric("airborne_time_front_right_s"));
  EXPECT_EQ(e.metric("airborne_time_rear_left_s"), e.metric("airborne_time_rear_right_s"));
  EXPECT_GT(e.metric("max_compression_fraction"), 0.4) << "more than the static 0.4 of the travel";
  EXPECT_GT(e.metric("peak_vertical_accel_m_per_s2"), 1.0);
  EXPECT_LT(e.metric("settle_time_s"), 3.0);
}

}  // namespace
}  // namespace tunesim
