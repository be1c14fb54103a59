// Readable debug frames: travel gauges beside each wheel, the grip-loss colour, the legend only
// when asked, camera distance / height options, and eyes kept above the track's surface. Real
// OSMesa rendering; pixel checks on the flat (unlit) gauge and marker colours, which reach the
// image exactly as the palette in debug_scene.hpp gives them.
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "render_fixture.hpp"
#include "sim_server/render/camera.hpp"
#include "sim_server/render/debug_scene.hpp"
#include "sim_server/render/hud.hpp"
#include "sim_server/render/renderer.hpp"

namespace tunesim {
namespace {

struct Rgb {
  int r, g, b;
};
Rgb to_rgb(const Eigen::Vector4f& c) {
  return {static_cast<int>(std::lround(255 * c[0])), static_cast<int>(std::lround(255 * c[1])),
          static_cast<int>(std::lround(255 * c[2]))};
}
bool near(const uint8_t* p, Rgb c, int tol = 3) {
  return std::abs(p[0] - c.r) <= tol && std::abs(p[1] - c.g) <= tol && std::abs(p[2] - c.b) <= tol;
}

class DebugFramesTest : public test::GymRendererSuite {
 protected:
  // RGBA rows of the frame; with save_as, the PNG of the same frame goes to build/tests/.
  static FrameResult render_rgba(const World& w, FrameParams p, const char* save_as = nullptr) {
    p.format = FrameFormat::RawRgba;
    FrameResult r = renderer_->render(w, FrameOverlay{}, p);
    EXPECT_TRUE(r.ok) << r.error;
    if (save_as && r.ok) {
      const std::vector<uint8_t> png = encode_png(r.bytes.data(), r.width, r.height, PngEncodeOptions{}).value();
      std::ofstream(std::string(TUNESIM_BIN_DIR) + "/../tests/" + save_as, std::ios::binary)
          .write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
    }
    return r;
  }
  static const uint8_t* at(const FrameResult& r, int x, int y) {
    return &r.bytes[(static_cast<size_t>(y) * r.width + x) * 4];
  }
  // Pixels of colour c in the rectangle [x0, x1) x [y0, y1).
  static int count(const FrameResult& r, Rgb c, int x0, int y0, int x1, int y1) {
    int n = 0;
    for (int y = std::max(0, y0); y < std::min(r.height, y1); ++y)
      for (int x = std::max(0, x0); x < std::min(r.width, x1); ++x) n += near(at(r, x, y), c);
    return n;
  }
};

// The car settled on the start straight, not sliding, no trails.
World settled_world(const Track& track) {
  World w = test::driven_world(track, 400, 0.0);
  for (auto& wheel : w.car.wheels) wheel.sliding = false;
  w.trails.count = 0;
  w.car.counters.damper_clamp_hits = 0;
  return w;
}

TEST_F(DebugFramesTest, TopViewShowsATravelGaugeBesideEachWheel) {
  const World w = settled_world(*track_);
  for (const auto& wheel : w.car.wheels) ASSERT_TRUE(wheel.in_contact);
  FrameParams p;
  p.camera = CameraKind::TopDown;
  p.hud = false;
  const FrameResult r = render_rgba(w, p, "debug_top.png");
  ASSERT_TRUE(r.ok);
  // Top-down, heading up the image: the car (4.2 m x 1.8 m, ~6.9 px/m at 45 m) around the
  // centre; wheels at about +-1.3 m along and +-0.8 m across. Each gauge lies outward from its
  // wheel: left wheels' gauges left of the car, right wheels' right, front above, rear below.
  const Rgb rail = to_rgb(debug_colors::kGaugeRail);
  const double len = w.car.wheels[0].suspension_length_m;
  const Rgb fill = to_rgb(suspension_color(len, w.params.suspension.min_length_m, w.params.suspension.max_length_m));
  const int cx = r.width / 2, cy = r.height / 2;
  struct Quadrant {
    const char* name;
    int x0, y0, x1, y1;
  };
  for (const Quadrant& q : {Quadrant{"front left", cx - 60, cy - 30, cx - 4, cy}, Quadrant{"front right", cx + 4, cy - 30, cx + 60, cy},
                            Quadrant{"rear left", cx - 60, cy, cx - 4, cy + 30}, Quadrant{"rear right", cx + 4, cy, cx + 60, cy + 30}}) {
    EXPECT_GE(count(r, rail, q.x0, q.y0, q.x1, q.y1), 15) << q.name << ": gauge rail pixels";
    EXPECT_GE(count(r, fill, q.x0, q.y0, q.x1, q.y1), 5) << q.name << ": gauge fill pixels";
  }
}

TEST_F(DebugFramesTest, ChaseViewShowsUprightGaugesOnBothSidesOfTheCar) {
  const World w = settled_world(*track_);
  FrameParams p;
  p.hud = false;
  const FrameResult r = render_rgba(w, p, "debug_chase.png");
  ASSERT_TRUE(r.ok);
  const Rgb rail = to_rgb(debug_colors::kGaugeRail), tick = to_rgb(debug_colors::kGaugeTick);
  const int cx = r.width / 2;
  const int left = count(r, rail, 0, 0, cx - 20, r.height), right = count(r, rail, cx + 20, 0, r.width, r.height);
  // An upright 0.8 m x 0.16 m rail ~9 m away covers ~28 x 5 px; the near (rear) pair at least.
  EXPECT_GE(left, 60);
  EXPECT_GE(right, 60);
  EXPECT_GE(count(r, tick, 0, 0, r.width, r.height), 10) << "white ticks at the current length";
}

TEST_F(DebugFramesTest, ASlidingWheelShowsTheGripLossColour) {
  World w = settled_world(*track_);
  FrameParams p;
  p.hud = false;
  const Rgb orange = to_rgb(debug_colors::kContactSliding);
  const FrameResult grip = render_rgba(w, p);
  ASSERT_TRUE(grip.ok);
  const int in_grip = count(grip, orange, 0, 0, grip.width, grip.height);
  w.car.wheels[2].sliding = true;  // rear left
  const FrameResult slide = render_rgba(w, p, "debug_chase_sliding.png");
  ASSERT_TRUE(slide.ok);
  const int sliding = count(slide, orange, 0, 0, slide.width, slide.height);
  EXPECT_EQ(in_grip, 0);
  // The contact marker (0.09 m radius, ~3 px at 9 m) is drawn over the wheel hiding it.
  EXPECT_GE(sliding, 9);
}

TEST_F(DebugFramesTest, DamperClampShowsARedMarkerAndAHudLine) {
  World w = settled_world(*track_);
  FrameParams p;
  p.hud = false;
  const Rgb red = to_rgb(debug_colors::kClamp);
  const FrameResult none = render_rgba(w, p);
  w.car.counters.damper_clamp_hits = 12;
  const FrameResult clamped = render_rgba(w, p);
  ASSERT_TRUE(none.ok && clamped.ok);
  EXPECT_EQ(count(none, red, 0, 0, none.width, none.height), 0);
  EXPECT_GE(count(clamped, red, 0, 0, clamped.width, clamped.height), 40);
  const auto lines = hud_lines(w, FrameOverlay{});
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[3], "DAMPER CLAMP 12 TICKS");
}

TEST_F(DebugFramesTest, TheLegendAppearsOnlyWithTheFlag) {
  const World w = settled_world(*track_);
  FrameParams p;
  p.hud = false;
  const FrameResult plain = render_rgba(w, p);
  p.legend = true;
  const FrameResult with = render_rgba(w, p, "debug_chase_legend.png");
  ASSERT_TRUE(plain.ok && with.ok);
  std::vector<uint8_t> probe(static_cast<size_t>(with.width) * with.height * 4, 0);
  const PixelRect box = draw_legend(probe, with.width, with.height);
  ASSERT_GT(box.width, 100);
  ASSERT_GT(box.height, 100);
  EXPECT_EQ(box.x, 0);
  EXPECT_EQ(box.y + box.height, with.height);  // bottom-left
  int inside = 0, outside = 0;
  for (int y = 0; y < with.height; ++y)
    for (int x = 0; x < with.width; ++x) {
      const bool in = x >= box.x && x < box.x + box.width && y >= box.y && y < box.y + box.height;
      const bool differs = std::memcmp(at(plain, x, y), at(with, x, y), 4) != 0;
      (in ? inside : outside) += differs;
    }
  EXPECT_EQ(outside, 0);
  EXPECT_GT(inside, box.width * box.height / 2);  // the dark panel covers it
  // Every legend swatch colour is there: e.g. the grip-loss orange and the outside-travel magenta.
  EXPECT_GT(count(with, to_rgb(debug_colors::kContactSliding), box.x, box.y, box.x + box.width, box.y + box.height), 20);
  EXPECT_GT(count(with, to_rgb(debug_colors::kOutsideTravel), box.x, box.y, box.x + box.width, box.y + box.height), 20);
  // Text the glyph font can draw.
  for (const std::string& l : legend_lines())
    for (char c : l) EXPECT_TRUE(hud_has_glyph(c)) << "'" << c << "' in " << l;
}

TEST_F(DebugFramesTest, TheCarShrinksWithTheChaseDistance) {
  World w = settled_world(*track_);
  // Pixels the car changes: the frame against the same eye with the car moved 5 km away.
  auto car_pixels = [&](double distance_m) {
    FrameParams p;
    p.hud = false;
    p.camera_distance_m = distance_m;
    const FrameResult with = render_rgba(w, p);
    const CameraPose pose = camera_pose(p, w, track_);
    World away = w;
    away.car.chassis.position_m += Vec3(5000, 5000, 0);
    for (auto& wheel : away.car.wheels) wheel.contact_point_m += Vec3(5000, 5000, 0);
    FrameParams f = p;
    f.camera = CameraKind::Free;
    f.eye_m = pose.eye_m;
    f.target_m = pose.target_m;
    const FrameResult empty = render_rgba(away, f);
    int n = 0;
    for (int y = 0; y < with.height; ++y)
      for (int x = 0; x < with.width; ++x) n += std::memcmp(at(with, x, y), at(empty, x, y), 3) != 0;
    return n;
  };
  const int near_px = car_pixels(6), far_px = car_pixels(24);
  // Area goes as 1 / distance^2: 4x farther -> ~1/16 (the gauges grow past 10 m: allow 1/4).
  EXPECT_GT(near_px, 2000);
  EXPECT_LT(far_px, near_px / 4) << "near " << near_px << " far " << far_px;
}

TEST_F(DebugFramesTest, DistanceAndHeightMoveTheChaseAndOrbitEyes) {
  World w = settled_world(*track_);
  const Vec3 car = w.car.chassis.position_m;
  const double yaw = car_yaw_rad(w.car.chassis);
  const Vec3 heading(std::cos(yaw), std::sin(yaw), 0);
  FrameParams p;
  p.camera_distance_m = 20;
  p.camera_height_m = 7;
  CameraPose chase = camera_pose(p, w, track_);
  EXPECT_NEAR((chase.eye_m - (car - 20 * heading + Vec3(0, 0, 7))).norm(), 0, 1e-9);
  p.camera = CameraKind::Orbit;
  p.orbit_angle_rad = kPi;  // behind
  CameraPose orbit = camera_pose(p, w, track_);
  EXPECT_NEAR((orbit.eye_m - (car - 20 * heading + Vec3(0, 0, 7))).norm(), 0, 1e-9);
  p.camera = CameraKind::TopDown;
  CameraPose top = camera_pose(p, w, track_);
  EXPECT_NEAR((top.eye_m - (car + Vec3(0, 0, 20))).norm(), 0, 1e-9);
  // 0 keeps the defaults: chase 8 m behind, 3 m up.
  FrameParams d;
  EXPECT_NEAR((camera_pose(d, w, track_).eye_m - (car - 8 * heading + Vec3(0, 0, 3))).norm(), 0, 1e-9);
  // Validation names the field, the value and the range.
  p.camera_distance_m = 0.5;
  EXPECT_NE(validate_frame_params(p).message().find("camera_distance_m = 0.5"), std::string::npos)
      << validate_frame_params(p).message();
  p.camera_distance_m = 0;
  p.camera_height_m = std::nan("");
  EXPECT_NE(validate_frame_params(p).message().find("camera_height_m"), std::string::npos);
  EXPECT_EQ(validate_frame_params(p).error().field, "camera_height_m");
}

// The banked hairpin of gym.toml: centre (150, 60), radius 60, bank 25 degrees raising the
// outside (right). At the apex (210, 60) the road's right edge (v = -8 m) is 8 sin 25 = 3.38 m
// up, and the fill embankment falls at 0.5 from there: 2 m further out it is still 2.38 m up.
World car_at_hairpin_apex(const Track& track) {
  World w = settled_world(track);
  w.car.chassis.position_m = Vec3(210, 60, track.height_m(210, 60) + 0.6);
  w.car.chassis.orientation = Quat(Eigen::AngleAxisd(kPi / 2, Vec3::UnitZ()));  // heading +y
  return w;
}

TEST_F(DebugFramesTest, OrbitEyeOutsideTheBankedHairpinStaysAboveTheEmbankment) {
  const World w = car_at_hairpin_apex(*track_);
  FrameParams p;
  p.camera = CameraKind::Orbit;
  p.orbit_angle_rad = -kPi / 2;  // to the car's right: the raised outside of the turn
  p.camera_distance_m = 10;
  p.camera_height_m = 0.5;
  const CameraPose raw = camera_pose(p, w);  // no track: the unclamped eye
  ASSERT_LT(raw.eye_m.z(), track_->height_m(raw.eye_m.x(), raw.eye_m.y())) << "the unclamped eye is inside the fill";
  const CameraPose pose = camera_pose(p, w, track_);
  EXPECT_GE(pose.eye_m.z(), track_->height_m(pose.eye_m.x(), pose.eye_m.y()) + kEyeClearanceM - 1e-6);
  EXPECT_GE(track_->project(pose.eye_m).signed_distance_m, kEyeClearanceM - 1e-6);
  EXPECT_NEAR(pose.eye_m.x(), raw.eye_m.x(), 0.5);  // lifted, not thrown away
  // The raised road edge 2.75 m inward (3.38 m up) no longer stands between the eye and the car.
  for (int i = 1; i <= 30; ++i) {
    const Vec3 q = pose.eye_m + (0.75 * i / 30.0) * (pose.target_m - pose.eye_m);
    EXPECT_GT(q.z(), track_->height_m(q.x(), q.y())) << "sight line below the surface at " << q.transpose();
  }
  p.hud = false;
  const FrameResult r = render_rgba(w, p, "debug_orbit_hairpin.png");
  ASSERT_TRUE(r.ok);
  // The car is in view: gauge rails near the image centre.
  EXPECT_GE(count(r, to_rgb(debug_colors::kGaugeRail), r.width / 2 - 100, r.height / 2 - 80, r.width / 2 + 100,
                  r.height / 2 + 80),
            20);
}

TEST_F(DebugFramesTest, FreeEyeUnderTheBankedRoadIsLiftedAboveIt) {
  const World w = car_at_hairpin_apex(*track_);
  FrameParams p;
  p.camera = CameraKind::Free;
  p.eye_m = Vec3(214, 50, 0.0);  // v = -4 m: the road there is 4 sin 25 = 1.69 m up
  p.target_m = w.car.chassis.position_m;
  ASSERT_LT(p.eye_m.z(), track_->height_m(p.eye_m.x(), p.eye_m.y()) - 1.0);
  const CameraPose pose = camera_pose(p, w, track_);
  const double surface = track_->height_m(pose.eye_m.x(), pose.eye_m.y());
  EXPECT_GE(pose.eye_m.z(), surface + kEyeClearanceM - 1e-6);
  EXPECT_GE(track_->project(pose.eye_m).signed_distance_m, kEyeClearanceM - 1e-6);
  p.hud = false;
  const FrameResult r = render_rgba(w, p, "debug_free_under_bank.png");
  ASSERT_TRUE(r.ok);
  // From above the road, the upper third of the frame is sky (never the underside of the road
  // and the ground, which a camera under the road sees).
  int sky = 0, total = 0;
  for (int y = 0; y < r.height / 3; y += 4)
    for (int x = 0; x < r.width; x += 4, ++total) {
      const uint8_t* px = at(r, x, y);
      sky += px[2] > px[1] + 20 || px[0] > px[1] + 40;  // violet / red-orange synthwave sky
    }
  EXPECT_GT(sky, total / 2) << sky << " of " << total;
}

TEST_F(DebugFramesTest, EyeOnTheFlatPlaneIsLiftedToo) {
  const Track flat = Track::flat_ground();
  EXPECT_NEAR(eye_above_surface(flat, Vec3(3, 4, -2)).z(), kEyeClearanceM, 1e-9);
  EXPECT_NEAR(eye_above_surface(flat, Vec3(3, 4, 5)).z(), 5, 1e-12);  // high enough: untouched
}

TEST_F(DebugFramesTest, ExampleFramePerCameraWithTheLegend) {
  World w = test::driven_world(*track_, 3000, 0.6);
  const char* names[] = {"debug_example_chase.png", "debug_example_orbit.png", "debug_example_top.png",
                         "debug_example_free.png"};
  for (int c = 0; c < 4; ++c) {
    FrameParams p;
    p.camera = static_cast<CameraKind>(c);
    p.orbit_angle_rad = 2.4;
    p.eye_m = w.car.chassis.position_m + Vec3(-6, 8, 3);
    p.target_m = w.car.chassis.position_m;
    p.legend = true;
    const FrameResult a = render_rgba(w, p, names[c]);
    const FrameResult b = render_rgba(w, p);
    ASSERT_TRUE(a.ok && b.ok) << names[c];
    EXPECT_EQ(a.bytes, b.bytes) << names[c] << ": same world, same params, same bytes";
  }
}

}  // namespace
}  // namespace tunesim
