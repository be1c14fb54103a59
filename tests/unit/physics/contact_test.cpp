// Newton (Gauss-Newton) closest-point search on the gym circuit's surface.
#include <cmath>

#include "physics_test_support.hpp"

namespace tunesim {
namespace {

// At a true closest point the offset p - S is orthogonal to both surface tangents.
double tangential_residual_m(const Track& track, const Vec3& p, const ClosestPoint& cp) {
  const SurfaceSample s = track.surface(cp.u_m, cp.v_m);
  const Vec3 r = p - s.position_m;
  return std::max(std::abs(r.dot(s.du.normalized())), std::abs(r.dot(s.dv.normalized())));
}

TEST(Contact, NewtonConvergesWithin12IterationsEverywhereOnTheGymCircuit) {
  const Track track = testing::load_track("gym.toml");
  uint32_t worst = 0;
  int samples = 0;
  for (double u = 0; u < track.length_m(); u += 0.5) {
    for (double v = -6; v <= 6; v += 1.5) {
      for (double height : {0.2, 0.35, 0.6}) {
        const SurfaceSample s = track.surface(u, v);
        const Vec3 p = s.position_m + height * s.normal;
        const ClosestPoint cp = track.project(p);  // cold start: coarse search, then Newton
        ASSERT_TRUE(cp.converged) << "u=" << u << " v=" << v;
        worst = std::max(worst, cp.iterations);
        EXPECT_LE(cp.iterations, 12u) << "u=" << u << " v=" << v;
        EXPECT_LT(tangential_residual_m(track, p, cp), 1e-9) << "u=" << u << " v=" << v;
        EXPECT_NEAR(cp.signed_distance_m, height, 1e-6) << "u=" << u << " v=" << v;
        ++samples;
      }
    }
  }
  EXPECT_GT(samples, 10000);
  RecordProperty("worst_iterations", static_cast<int>(worst));
}

TEST(Contact, WarmStartFromTheLastTickConvergesNoSlowerAndToTheSamePoint) {
  const Track track = testing::load_track("gym.toml");
  const SurfaceSample s = track.surface(66.0, 1.0);  // on the tallest bump
  const Vec3 p = s.position_m + 0.35 * s.normal;
  const ClosestPoint warm = track.closest_point(p, 66.0 + 1e-4, 1.0);
  // A start far from p is replaced by p's horizontal foot on the centre line (global, closed form).
  const ClosestPoint cold = track.closest_point(p, 60.0, 0.0);
  EXPECT_TRUE(warm.converged);
  EXPECT_TRUE(cold.converged);
  EXPECT_LE(warm.iterations, cold.iterations);
  EXPECT_LT((warm.point_m - cold.point_m).norm(), 1e-9);
  EXPECT_NEAR(warm.signed_distance_m, 0.35, 1e-9);
}

TEST(Track, GymCircuitClosesAndHasBankedTurnBumpsAndBlockers) {
  const Track track = testing::load_track("gym.toml");
  EXPECT_LT(track.closure_error_m(), 1e-9);
  double max_bank_deg = 0;
  for (double u = 0; u < track.length_m(); u += 1) max_bank_deg = std::max(max_bank_deg, std::abs(track.centreline(u).bank_rad) * 180 / kPi);
  EXPECT_GE(max_bank_deg, 20.0);
  EXPECT_LE(max_bank_deg, 30.0);
  EXPECT_FALSE(track.description().bumps.empty());
  EXPECT_FALSE(track.bollards().empty());
  EXPECT_FALSE(track.wall_pieces().empty());
}

TEST(Track, LoaderNamesTheKeyAndRangeOfBadValues) {
  auto r = parse_track_toml("[[segment]]\nkind = \"arc\"\nturn = \"left\"\nradius_m = 50\nangle_deg = 360\nbank_deg = 80\n", "bad.toml");
  ASSERT_FALSE(r.ok());
  const std::string msg = r.error().message;
  EXPECT_NE(msg.find("segment[0].bank_deg"), std::string::npos) << msg;
  EXPECT_NE(msg.find("80"), std::string::npos) << msg;
  EXPECT_NE(msg.find("[0, 45]"), std::string::npos) << msg;
}

TEST(Track, LoaderRejectsUnknownKeysAndOpenLoops) {
  auto typo = parse_track_toml("[[segment]]\nkind = \"straight\"\nlenght_m = 10\n", "typo.toml");
  ASSERT_FALSE(typo.ok());
  EXPECT_NE(typo.error().message.find("lenght_m"), std::string::npos);
  auto open = parse_track_toml("[[segment]]\nkind = \"straight\"\nlength_m = 10\n", "open.toml");
  ASSERT_FALSE(open.ok());
  EXPECT_NE(open.error().message.find("does not close"), std::string::npos);
}

}  // namespace
}  // namespace tunesim
