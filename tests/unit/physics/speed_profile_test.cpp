// The path follower's speed profile skips samples that cannot lower its target (equal curvature
// and bank further ahead) and reads curvature and bank without the centreline's trigonometry.
// curvature_bank also says how far ahead its values hold, so whole stretches are skipped.
// All are speed-ups only: the results must be the bits of the plain definition,
//   target(u, v) = min(v_max, min over d = 0, 2, 4 ... <= v^2 / (2 a) + 10 of sqrt(v_c(u + d)^2 + 2 a d)),
//   v_c(u) = min(v_max, sqrt((a_lat + g tan|bank(u)|) / |k(u)|)), v_max where |k| < 1e-9,
// evaluated here at every sample from Track::centreline, as the follower did before.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "physics_test_support.hpp"
#include "sim_server/core/det_math.hpp"
#include "sim_server/driver/path_follower.hpp"

namespace tunesim {
namespace {

double reference_corner_speed(const Track& track, const DriverSettings& s, double u_m) {
  const CentrelineSample c = track.centreline(u_m);
  const double k = std::abs(c.curvature_per_m);
  if (k < 1e-9) return s.max_speed_m_per_s;
  const double a = s.max_lateral_accel_m_per_s2 + 9.81 * det::tan(std::abs(c.bank_rad));
  return std::min(s.max_speed_m_per_s, std::sqrt(a / k));
}

double reference_speed_limit(const Track& track, const DriverSettings& s, double u_m, double speed) {
  double target = s.max_speed_m_per_s;
  const double horizon = speed * speed / (2 * s.braking_decel_m_per_s2) + 10.0;
  for (double d = 0; d <= horizon; d += 2.0) {
    const double v = reference_corner_speed(track, s, u_m + d);
    target = std::min(target, std::sqrt(v * v + 2 * s.braking_decel_m_per_s2 * d));
  }
  return target;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(SpeedProfile, CurvatureAndBankAreTheCentrelinesBits) {
  const Track track = testing::load_track("gym.toml");
  int differing = 0, banked = 0;
  // Past both ends too (the follower looks ahead across the start line).
  for (double u = -50; u < track.length_m() + 150; u += 0.37) {
    const CentrelineSample c = track.centreline(u);
    const CurvatureBank kb = track.curvature_bank(u);
    differing += !same_bits(c.curvature_per_m, kb.curvature_per_m) || !same_bits(c.bank_rad, kb.bank_rad);
    banked += kb.bank_rad != 0;
  }
  EXPECT_EQ(differing, 0);
  EXPECT_GT(banked, 100);  // the hairpin's bank, transitions included, was sampled
}

TEST(SpeedProfile, StretchesOfEqualCurvatureAndBankHold) {
  // Every u' in [u, u + same_for_m) gives u's values; the stretches are long on straights and on
  // the full bank (the hairpin: 188.5 m with 30 m transitions), empty inside the transitions.
  const Track track = testing::load_track("gym.toml");
  int broken = 0, long_stretches = 0, empty = 0;
  for (double u = -20; u < track.length_m() + 60; u += 0.71) {
    double same_for_m = -1;
    const CurvatureBank c = track.curvature_bank(u, &same_for_m);
    ASSERT_GE(same_for_m, 0);
    long_stretches += same_for_m > 50;
    empty += same_for_m == 0;
    for (double f : {0.0, 0.25, 0.5, 0.9, 0.999999, 1.0 - 1e-12}) {
      const CurvatureBank o = track.curvature_bank(u + f * same_for_m);
      broken += !same_bits(o.curvature_per_m, c.curvature_per_m) || !same_bits(o.bank_rad, c.bank_rad);
    }
  }
  EXPECT_EQ(broken, 0);
  EXPECT_GT(long_stretches, 200);
  EXPECT_GT(empty, 50);  // 2 x 30 m of transitions sampled every 0.71 m
}

TEST(SpeedProfile, SkippingGivesThePlainDefinitionsBits) {
  const Track track = testing::load_track("gym.toml");
  for (DriverSettings s : {DriverSettings{}, DriverSettings{.max_speed_m_per_s = 45, .braking_decel_m_per_s2 = 2.5}}) {
    const PathFollower follower(track, s);
    int differing = 0, below_max = 0;
    for (double u = 0; u < track.length_m(); u += 1.3) {
      for (double v : {0.0, 7.5, 16.6, 25.0, 33.3, 44.0}) {
        const double got = follower.speed_limit_ahead(u, v), want = reference_speed_limit(track, s, u, v);
        differing += !same_bits(got, want);
        below_max += want < s.max_speed_m_per_s;
      }
    }
    EXPECT_EQ(differing, 0);
    EXPECT_GT(below_max, 500);  // corners ahead lowered the target often: the skip was exercised
  }
}

}  // namespace
}  // namespace tunesim
