// The world around a loop: road (half width + shoulder), embankment ramps and flat ground.
// Heights are checked against values worked by hand from the gym circuit's geometry; closest
// points are checked against a brute-force search over the height field, and convergence is
// checked on a dense sampling of everything a wheel can reach.
#include <cmath>

#include "physics_test_support.hpp"

namespace tunesim {
namespace {

constexpr double kDeg = kPi / 180;

// Gym circuit by hand (data/tracks/gym.toml): start (0,0) heading +x; a 150 m straight; a left
// hairpin of radius 60 centred at (150, 60), banked 25 degrees with the outside (right, +x at its
// middle) raised; at u = 150 + 30 pi its middle is (210, 60) heading +y, left normal N = (-1, 0).
// Road half width W = 6 + 2 (shoulder) = 8 m; ground z = 0; embankment slope 0.5.
const Vec3 kHairpinMiddle(210, 60, 0);

TEST(TrackGround, HairpinCrossSectionHeightsMatchTheHandWorkedProfile) {
  const Track track = testing::load_track("gym.toml");
  ASSERT_DOUBLE_EQ(track.road_half_width_m(), 8.0);
  // Lateral l (along N = -x) maps to world x = 210 - l.
  auto h = [&](double lateral) { return track.height_m(210 - lateral, 60); };
  // On the road: v = l / cos 25, z = -v sin 25 = -l tan 25.
  EXPECT_NEAR(h(-3), 3 * std::tan(25 * kDeg), 1e-9);
  EXPECT_NEAR(h(2), -2 * std::tan(25 * kDeg), 1e-9);
  // Raised outside edge at horizontal offset 8 cos 25 = 7.2505 m, height 8 sin 25 = 3.3809 m; the
  // fill falls at 0.5 over 3.3809 / 0.5 = 6.7619 m to the ground.
  const double edge_off = 8 * std::cos(25 * kDeg), edge_z = 8 * std::sin(25 * kDeg);
  EXPECT_NEAR(h(-(edge_off + 2)), edge_z - 1.0, 1e-9);
  EXPECT_NEAR(h(-(edge_off + 6)), edge_z - 3.0, 1e-9);
  EXPECT_NEAR(h(-(edge_off + 7)), 0.0, 1e-12);
  // Sunk inside edge: a cut rising at 0.5 from -3.3809 m back up to the ground.
  EXPECT_NEAR(h(edge_off + 2), -edge_z + 1.0, 1e-9);
  EXPECT_NEAR(h(edge_off + 7), 0.0, 1e-12);
  // The old endless slope put z = 478 m at x = 1,231 m: now it is ground.
  EXPECT_EQ(track.height_m(1231, 60), 0.0);
  const ClosestPoint far = track.project(Vec3(1231, 60, 0.5));
  EXPECT_EQ(far.piece, SurfacePiece::Ground);
  EXPECT_NEAR(far.signed_distance_m, 0.5, 1e-12);
  EXPECT_NEAR(far.point_m.z(), 0.0, 1e-12);
}

TEST(TrackGround, InfieldOfTheTightArcsIsFlatGroundWithTheNormalUp) {
  const Track track = testing::load_track("gym.toml");
  // The first 30 m arc is centred at (0, 90) (back straight ends at (0, 120) heading -x).
  for (double r : {0.0, 5.0, 15.0, 21.0}) {
    for (double a = 0; a < 2 * kPi; a += kPi / 8) {
      const Vec3 p(r * std::cos(a), 90 + r * std::sin(a), 0.35);
      const ClosestPoint cp = track.project(p);
      ASSERT_TRUE(cp.converged);
      EXPECT_GT(cp.normal.z(), 0.999) << "r=" << r << " a=" << a;
      EXPECT_NEAR(cp.signed_distance_m, 0.35, 1e-9) << "r=" << r << " a=" << a;
    }
  }
}

TEST(TrackGround, ClosestPointIsNearestOnTheHeightFieldNearEdgesAndEmbankments) {
  const Track track = testing::load_track("gym.toml");
  int checked = 0;
  // Across the hairpin's middle, both sides, including the creases at edge, ramp and foot.
  for (double lateral = -18; lateral <= 18; lateral += 0.75) {
    for (double height : {0.1, 0.35, 0.8}) {
      const double x = 210 - lateral, y = 60;
      const Vec3 p(x, y, track.height_m(x, y) + height);
      const ClosestPoint cp = track.project(p);
      ASSERT_TRUE(cp.converged) << lateral;
      const double d = (p - cp.point_m).norm();
      EXPECT_NEAR(cp.signed_distance_m, d, 1e-9) << lateral;
      EXPECT_LE(d, height + 1e-9) << "the point straight below is a surface point, l=" << lateral;
      EXPECT_NEAR(cp.point_m.z(), track.height_m(cp.point_m.x(), cp.point_m.y()), 1e-6) << lateral;
      // Brute force on a 2 cm grid of the height field around p: nothing nearer than d.
      double best = 1e9;
      for (double dx = -d; dx <= d; dx += 0.02)
        for (double dy = -d; dy <= d; dy += 0.02) {
          const Vec3 q(x + dx, y + dy, track.height_m(x + dx, y + dy));
          best = std::min(best, (p - q).norm());
        }
      EXPECT_GE(best, d - 1e-6) << "a surface point is nearer than the reported one at l=" << lateral;
      EXPECT_LE(best, d + 0.02) << "the grid found nothing near the reported distance at l=" << lateral;
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
}

// Every point a wheel centre can reach, on and off the circuit: along the whole loop every 0.5 m,
// lateral offsets from -24 m to +24 m (road, shoulders, creases, ramps, ground, infield) at three
// heights above the world, plus a 4 m grid over the whole infield and surroundings.
TEST(TrackGround, ContactSearchConvergesEverywhereAWheelCanReach) {
  const Track track = testing::load_track("gym.toml");
  uint32_t worst = 0, worst_piece = 0;
  int samples = 0;
  auto check = [&](const Vec3& p, double height) {
    const ClosestPoint cp = track.project(p);
    ASSERT_TRUE(cp.converged) << p.transpose();
    ASSERT_GT(cp.normal.z(), 0.0) << "normal points down at " << p.transpose();
    ASSERT_GT(cp.signed_distance_m, 0.0) << p.transpose();
    ASSERT_LE(cp.signed_distance_m, height + 1e-9) << p.transpose();
    worst = std::max(worst, cp.iterations);
    worst_piece = std::max(worst_piece, cp.max_piece_iterations);
    ++samples;
  };
  for (double u = 0; u < track.length_m(); u += 0.5) {
    const CentrelineSample c = track.centreline(u);
    const Vec3 n(-std::sin(c.heading_rad), std::cos(c.heading_rad), 0);
    for (double lateral = -24; lateral <= 24; lateral += 1.0)
      for (double height : {0.1, 0.35, 1.0}) {
        const Vec3 xy = c.position_m + lateral * n;
        check(Vec3(xy.x(), xy.y(), track.height_m(xy.x(), xy.y()) + height), height);
      }
  }
  for (double x = -60; x <= 280; x += 4)
    for (double y = -60; y <= 180; y += 4) check(Vec3(x, y, track.height_m(x, y) + 0.35), 0.35);
  EXPECT_GT(samples, 10000);
  // Newton converges quadratically inside a piece (<= 4 steps including the final check from
  // the horizontal foot); on a crease the bound is active and up to three pieces are solved.
  EXPECT_LE(worst_piece, 6u) << "worst Newton iteration count of one piece";
  EXPECT_LE(worst, 10u) << "worst Newton iteration count summed over the pieces searched";
  RecordProperty("worst_iterations", static_cast<int>(worst));
  std::printf("contact search: %d points, worst %u iterations summed over pieces, %u in one piece\n", samples,
              worst, worst_piece);
}

TEST(TrackGround, LoaderReadsGroundKeysAndNamesBadOnes) {
  auto ok = parse_track_toml("shoulder_width_m = 1.5\nground_z_m = -0.5\nembankment_slope = 1.0\n"
                             "[[segment]]\nkind = \"arc\"\nturn = \"left\"\nradius_m = 40\nangle_deg = 360\n",
                             "ok.toml");
  ASSERT_TRUE(ok.ok()) << ok.error().message;
  const Track& t = *ok;
  EXPECT_DOUBLE_EQ(t.road_half_width_m(), 7.5);
  // Edge at z 0 above ground -0.5: a 0.5 m fill at slope 1, so 0.5 m past the edge it is ground.
  // Centre (0, 40); the inside edge is at r = 40 - 7.5 = 32.5, i.e. y = 7.5 below the centre.
  EXPECT_NEAR(t.height_m(0, 7.5 + 0.25), -0.25, 1e-9);
  EXPECT_NEAR(t.height_m(0, 7.5 + 1.0), -0.5, 1e-12);
  EXPECT_NEAR(t.height_m(0, 7.5 - 1.0), 0.0, 1e-12);  // on the road
  auto bad = parse_track_toml("embankment_slope = 5\n[[segment]]\nkind = \"arc\"\nturn = \"left\"\nradius_m = 40\nangle_deg = 360\n", "bad.toml");
  ASSERT_FALSE(bad.ok());
  const std::string msg = bad.error().message;
  EXPECT_NE(msg.find("embankment_slope"), std::string::npos) << msg;
  EXPECT_NE(msg.find("[0.1, 2]"), std::string::npos) << msg;
}

TEST(TrackGround, LoaderRefusesAnArcTooTightForItsInsideEmbankment) {
  // Bank 40 degrees: the inside edge sinks 8 sin 40 = 5.14 m, its cut is 10.3 m wide at slope
  // 0.5, so the inside needs 8 cos 40 + 10.3 + 1 = 17.4 m of radius; 12 m folds at the centre.
  auto r = parse_track_toml("[[segment]]\nkind = \"arc\"\nturn = \"left\"\nradius_m = 12\nangle_deg = 360\nbank_deg = 40\n", "tight.toml");
  ASSERT_FALSE(r.ok());
  const std::string msg = r.error().message;
  EXPECT_NE(msg.find("segment[0].radius_m"), std::string::npos) << msg;
  EXPECT_NE(msg.find("17.4"), std::string::npos) << msg;
}

}  // namespace
}  // namespace tunesim
