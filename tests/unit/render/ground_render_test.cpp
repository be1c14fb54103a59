// The world beyond the road is drawn: looking across the middle of the gym's banked hairpin (road edge at x = 210 + 8 cos 25 = 217.25, fill down to the ground at x = 224.0), the
// road, the embankment and the ground show as three different colours, and the ground mesh
// never covers the sunk inside of the turn.
#include <fstream>

#include <gtest/gtest.h>

#include "render_fixture.hpp"
#include "sim_server/render/renderer.hpp"
#include "sim_server/render/scene_geometry.hpp"

namespace tunesim {
namespace {

TEST(GroundGeometry, RampsAreTiltedGroundIsFlatAndNeverAboveTheSunkRoad) {
  const Track track = test::load_gym();
  const SceneGeometry g = build_scene_geometry(track);
  int tilted = 0, flat = 0;
  for (const SurfaceVertex& v : g.ground.vertices) {
    if (v.normal[2] < 0.999f) {
      ++tilted;
    } else {
      ++flat;
      EXPECT_FLOAT_EQ(v.position[2], static_cast<float>(track.ground_z_m()));
    }
  }
  EXPECT_GT(tilted, 100) << "no embankment drawn";
  EXPECT_GT(flat, 100) << "no ground drawn";
  // No flat ground triangle may have its centroid over the road (where the road is sunk at the
  // hairpin's inside it would hide it).
  for (size_t i = 0; i + 2 < g.ground.indices.size(); i += 3) {
    const SurfaceVertex& a = g.ground.vertices[g.ground.indices[i]];
    const SurfaceVertex& b = g.ground.vertices[g.ground.indices[i + 1]];
    const SurfaceVertex& c = g.ground.vertices[g.ground.indices[i + 2]];
    if (a.normal[2] < 0.999f) continue;
    const double x = (a.position[0] + b.position[0] + c.position[0]) / 3.0;
    const double y = (a.position[1] + b.position[1] + c.position[1]) / 3.0;
    ASSERT_NE(track.project(Vec3(x, y, 1)).piece, SurfacePiece::Road) << "ground over the road at " << x << ", " << y;
  }
}

TEST(GroundRender, TopViewOfTheHairpinEdgeShowsRoadEmbankmentAndGround) {
  const Track track = test::load_gym();
  Renderer renderer;
  ASSERT_EQ(renderer.init().message(), "");
  renderer.set_scene(build_scene_geometry(track));
  const World w = make_world(track, test::default_physics());
  FrameParams p;
  p.camera = CameraKind::Free;
  // From 12 m up and 12 m back, looking across the edge: image x = world x (right), the
  // middle row ~17 m away spans x = 220.5 +- ~17 m (91 degrees across at 16:9).
  p.eye_m = Vec3(220.5, 48, 12);
  p.target_m = Vec3(220.5, 60, 0);
  p.hud = false;
  p.format = FrameFormat::RawRgba;
  FrameResult r = renderer.render(w, FrameOverlay{}, p);
  ASSERT_TRUE(r.ok) << r.error;
  p.format = FrameFormat::Png;
  FrameResult png = renderer.render(w, FrameOverlay{}, p);
  std::ofstream(std::string(TUNESIM_BIN_DIR) + "/../tests/ground_top_view.png", std::ios::binary)
      .write(reinterpret_cast<const char*>(png.bytes.data()), static_cast<std::streamsize>(png.bytes.size()));
  // Mean colours around the middle row: left edge (road, x < 208), centre (ramp, x ~ 220.5),
  // right edge (ground, x > 232).
  auto mean = [&](int x0, int x1) {
    double s[3] = {0, 0, 0};
    int n = 0;
    for (int y = r.height / 2 - 10; y < r.height / 2 + 10; ++y)
      for (int x = x0; x < x1; ++x, ++n)
        for (int c = 0; c < 3; ++c) s[c] += r.bytes[(static_cast<size_t>(y) * r.width + x) * 4 + c];
    return Vec3(s[0] / n, s[1] / n, s[2] / n);
  };
  const Vec3 left = mean(5, r.width / 8), mid = mean(r.width / 2 - 10, r.width / 2 + 10),
             right = mean(r.width - r.width / 8, r.width - 5);
  EXPECT_GT((left - mid).norm(), 20.0) << left.transpose() << " | " << mid.transpose();
  EXPECT_GT((mid - right).norm(), 20.0) << mid.transpose() << " | " << right.transpose();
  EXPECT_GT((left - right).norm(), 20.0) << left.transpose() << " | " << right.transpose();
}

}  // namespace
}  // namespace tunesim
