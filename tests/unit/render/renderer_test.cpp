// Real OSMesa rendering: sky colours, car visibility, determinism, formats, sizes, errors.
#include "sim_server/render/renderer.hpp"

#include <cstdlib>
#include <fstream>

#include <gtest/gtest.h>

#include "render_fixture.hpp"
#include "sim_server/render/sky_params.hpp"

namespace tunesim {
namespace {

using test::pixel;

class RendererTest : public test::GymRendererSuite {
 protected:
  static DecodedImage render_png(const World& w, const FrameParams& p, const char* dump_name = nullptr) {
    FrameResult r = renderer_->render(w, FrameOverlay{}, p);
    EXPECT_TRUE(r.ok) << r.error;
    if (dump_name) {
      std::ofstream(std::string(TUNESIM_BIN_DIR) + "/../tests/" + dump_name, std::ios::binary)
          .write(reinterpret_cast<const char*>(r.bytes.data()), static_cast<std::streamsize>(r.bytes.size()));
    }
    auto img = decode_png(r.bytes.data(), r.bytes.size());
    EXPECT_TRUE(img) << (img ? "" : img.error().message);
    return img ? *img : DecodedImage{};
  }
};

FrameParams free_camera(const Vec3& eye, const Vec3& dir) {
  FrameParams p;
  p.camera = CameraKind::Free;
  p.eye_m = eye;
  p.target_m = eye + 100.0 * dir;
  p.hud = false;
  return p;
}

TEST_F(RendererTest, SkyIsRedOrangeNearTheSunAndBlueVioletAwayFromIt) {
  const World w = test::driven_world(*track_, 10);
  const Vec3 sun = sun_direction(renderer_->sky());
  const Vec3 eye(0, 0, 30);
  // Looking straight at the sun: the centre and a ring around it are red/orange.
  DecodedImage at_sun = render_png(w, free_camera(eye, sun), "sky_at_sun.png");
  ASSERT_FALSE(at_sun.rgba.empty());
  const int cx = at_sun.width / 2, cy = at_sun.height / 2;
  for (int dx : {-60, 0, 60}) {
    const uint8_t* p = pixel(at_sun, cx + dx, cy - 40);
    EXPECT_GT(p[0], p[2] + 40) << "at dx " << dx << ": rgb " << int(p[0]) << " " << int(p[1]) << " " << int(p[2]);
  }
  // Looking up and away from the sun: blue/violet.
  const Vec3 away = Vec3(-sun.x(), -sun.y(), 0.9).normalized();
  DecodedImage far = render_png(w, free_camera(eye, away), "sky_away.png");
  ASSERT_FALSE(far.rgba.empty());
  int blue = 0, total = 0;
  for (int y = 0; y < far.height; y += 17)
    for (int x = 0; x < far.width; x += 17) {
      const uint8_t* p = pixel(far, x, y);
      blue += p[2] > p[0];
      ++total;
    }
  EXPECT_GT(blue, total * 95 / 100) << blue << " of " << total << " samples have B > R";
}

TEST_F(RendererTest, ChaseViewShowsTheCar) {
  const World w = test::driven_world(*track_, 1500);
  FrameParams p;  // chase camera
  p.hud = false;
  DecodedImage with_car = render_png(w, p, "chase.png");
  // The empty scene at the same camera: the car moved far below the track.
  World empty = w;
  empty.car.chassis.position_m.z() -= 1000;
  for (auto& wheel : empty.car.wheels) wheel.in_contact = false;
  empty.trails.count = 0;
  // Same camera pose: a free camera placed where the chase camera was.
  const double yaw = std::atan2((w.car.chassis.orientation * Vec3::UnitX()).y(),
                                (w.car.chassis.orientation * Vec3::UnitX()).x());
  const Vec3 heading(std::cos(yaw), std::sin(yaw), 0);
  FrameParams same = p;
  same.camera = CameraKind::Free;
  same.eye_m = w.car.chassis.position_m - 8.0 * heading + Vec3(0, 0, 3.0);
  same.target_m = w.car.chassis.position_m + 4.0 * heading + Vec3(0, 0, 0.3);
  DecodedImage without_car = render_png(empty, same, "chase_empty.png");
  DecodedImage with_car_free = render_png(w, same);
  ASSERT_FALSE(with_car.rgba.empty() || without_car.rgba.empty() || with_car_free.rgba.empty());
  EXPECT_EQ(with_car.rgba, with_car_free.rgba) << "chase camera is not where it is documented to be";
  int differing = 0, centre_differing = 0;
  for (int y = 0; y < with_car.height; ++y)
    for (int x = 0; x < with_car.width; ++x) {
      const uint8_t* a = pixel(with_car, x, y);
      const uint8_t* b = pixel(without_car, x, y);
      const bool diff = std::abs(a[0] - b[0]) + std::abs(a[1] - b[1]) + std::abs(a[2] - b[2]) > 30;
      differing += diff;
      if (std::abs(x - with_car.width / 2) < with_car.width / 6 && std::abs(y - with_car.height / 2) < with_car.height / 4)
        centre_differing += diff;
    }
  const int total = with_car.width * with_car.height;
  EXPECT_GT(differing, total / 50) << "the car covers too few pixels";
  EXPECT_GT(centre_differing, differing / 2) << "the car is not near the image centre";
}

TEST_F(RendererTest, SameStateRendersToTheSameBytes) {
  const World w = test::driven_world(*track_, 700);
  for (CameraKind cam : {CameraKind::Chase, CameraKind::Orbit, CameraKind::TopDown}) {
    FrameParams p;
    p.camera = cam;
    p.orbit_angle_rad = 2.0;
    FrameResult a = renderer_->render(w, FrameOverlay{}, p);
    FrameResult b = renderer_->render(w, FrameOverlay{}, p);
    ASSERT_TRUE(a.ok && b.ok) << a.error << b.error;
    EXPECT_EQ(a.bytes, b.bytes) << "camera " << int(cam);
  }
  // A different state gives a different image.
  const World later = test::driven_world(*track_, 900);
  FrameParams p;
  EXPECT_NE(renderer_->render(w, {}, p).bytes, renderer_->render(later, {}, p).bytes);
}

TEST_F(RendererTest, RawRgbaHasTheRequestedSizeAndMatchesThePng) {
  const World w = test::driven_world(*track_, 300);
  FrameParams p;
  p.width = 321;
  p.height = 123;
  p.format = FrameFormat::RawRgba;
  FrameResult raw = renderer_->render(w, {}, p);
  ASSERT_TRUE(raw.ok) << raw.error;
  EXPECT_EQ(raw.bytes.size(), size_t(321) * 123 * 4);
  EXPECT_EQ(raw.width, 321);
  EXPECT_EQ(raw.height, 123);
  EXPECT_EQ(raw.tick, w.tick);
  p.format = FrameFormat::Png;
  FrameResult png = renderer_->render(w, {}, p);
  ASSERT_TRUE(png.ok) << png.error;
  auto decoded = decode_png(png.bytes.data(), png.bytes.size());
  ASSERT_TRUE(decoded) << decoded.error().message;
  const DecodedImage& img = *decoded;
  EXPECT_EQ(img.width, 321);
  EXPECT_EQ(img.height, 123);
  ASSERT_EQ(img.rgba.size(), raw.bytes.size());
  size_t first_diff = img.rgba.size();
  for (size_t i = 0; i < img.rgba.size(); ++i)
    if (img.rgba[i] != raw.bytes[i]) {
      first_diff = i;
      break;
    }
  EXPECT_EQ(first_diff, img.rgba.size()) << "first differing byte (pixel " << first_diff / 4 << ")";
  EXPECT_LT(png.bytes.size(), raw.bytes.size() / 2);
}

TEST_F(RendererTest, RowsAreTopToBottom) {
  // A free camera looking at the horizon: sky on top (bright), dark ground below.
  const World w = test::driven_world(*track_, 10);
  const Vec3 sun = sun_direction(renderer_->sky());
  FrameParams p = free_camera(Vec3(0, 0, 2), Vec3(-sun.x(), -sun.y(), 0).normalized());
  p.format = FrameFormat::RawRgba;
  FrameResult r = renderer_->render(w, {}, p);
  ASSERT_TRUE(r.ok) << r.error;
  auto brightness = [&](int y) {
    int sum = 0;
    for (int x = 0; x < r.width; ++x)
      for (int c = 0; c < 3; ++c) sum += r.bytes[(static_cast<size_t>(y) * r.width + x) * 4 + c];
    return sum;
  };
  // Just above the horizon (violet glow) is brighter than just below (dark ground).
  EXPECT_GT(brightness(r.height / 2 - 10), brightness(r.height - 5));
}

TEST_F(RendererTest, SmallestAndLargestSizesRender) {
  const World w = test::driven_world(*track_, 10);
  for (auto [wd, ht] : {std::pair{16, 16}, std::pair{1920, 1080}}) {
    FrameParams p;
    p.width = wd;
    p.height = ht;
    FrameResult r = renderer_->render(w, {}, p);
    ASSERT_TRUE(r.ok) << r.error;
    auto img = decode_png(r.bytes.data(), r.bytes.size());
    ASSERT_TRUE(img) << img.error().message;
    EXPECT_EQ(img->width, wd);
    EXPECT_EQ(img->height, ht);
  }
}

TEST_F(RendererTest, BadRequestsNameTheField) {
  const World w = test::driven_world(*track_, 10);
  struct Case {
    FrameParams p;
    const char* field;
  };
  std::vector<Case> cases;
  FrameParams p;
  p.width = 15;
  cases.push_back({p, "width = 15"});
  p = {};
  p.width = 1921;
  cases.push_back({p, "width = 1921"});
  p = {};
  p.height = 1081;
  cases.push_back({p, "height = 1081"});
  p = {};
  p.camera = static_cast<CameraKind>(7);
  cases.push_back({p, "camera = 7"});
  p = {};
  p.format = static_cast<FrameFormat>(9);
  cases.push_back({p, "format = 9"});
  p = {};
  p.camera = CameraKind::Free;
  p.eye_m = p.target_m;
  cases.push_back({p, "target_m"});
  p = {};
  p.camera = CameraKind::Free;
  p.eye_m.x() = std::nan("");
  cases.push_back({p, "eye_m"});
  for (const Case& c : cases) {
    FrameResult r = renderer_->render(w, {}, c.p);
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.error.find(c.field), std::string::npos) << r.error;
    EXPECT_TRUE(r.bytes.empty());
  }
  EXPECT_NE(validate_frame_params(cases[0].p).message().find("[16, 1920]"), std::string::npos);
}

TEST_F(RendererTest, SkyCubeMapIsRenderedOnlyWhenItsParametersChange) {
  const World w = test::driven_world(*track_, 10);
  FrameParams p;
  p.width = 64;
  p.height = 64;
  ASSERT_TRUE(renderer_->render(w, {}, p).ok);
  const uint64_t before = renderer_->sky_renders();
  ASSERT_TRUE(renderer_->render(w, {}, p).ok);
  EXPECT_EQ(renderer_->sky_renders(), before);
  SkyParams sky = renderer_->sky();
  const SkyParams original = sky;
  EXPECT_EQ(renderer_->set_sky(sky).message(), "");
  ASSERT_TRUE(renderer_->render(w, {}, p).ok);
  EXPECT_EQ(renderer_->sky_renders(), before) << "same parameters must not redraw the cube map";
  sky.cloud_cover = 0.9;
  EXPECT_EQ(renderer_->set_sky(sky).message(), "");
  ASSERT_TRUE(renderer_->render(w, {}, p).ok);
  EXPECT_EQ(renderer_->sky_renders(), before + 1);
  sky.star_density = 2;
  const auto refused = renderer_->set_sky(sky);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("sky.star_density = 2"), std::string::npos);
  EXPECT_EQ(refused.error().field, "sky.star_density");
  EXPECT_EQ(refused.error().value, "2");
  EXPECT_EQ(refused.error().range, "[0, 1]");
  EXPECT_EQ(renderer_->set_sky(original).message(), "");
}

TEST_F(RendererTest, HudChangesWithPausedAndReplaying) {
  const World w = test::driven_world(*track_, 10);
  FrameParams p;
  FrameOverlay playing, paused;
  paused.paused = true;
  FrameResult a = renderer_->render(w, playing, p);
  FrameResult b = renderer_->render(w, paused, p);
  ASSERT_TRUE(a.ok && b.ok);
  EXPECT_NE(a.bytes, b.bytes);
  p.hud = false;
  FrameResult c = renderer_->render(w, playing, p);
  FrameResult d = renderer_->render(w, paused, p);
  EXPECT_EQ(c.bytes, d.bytes);
}

TEST(RendererStart, MissingOsMesaLibraryIsAClearError) {
  RendererOptions o;
  o.context.osmesa_library = "libOSMesa-does-not-exist.so.99";
  Renderer r(o);
  const auto init = r.init();
  ASSERT_FALSE(init);
  const std::string e = init.error().message;
  EXPECT_NE(e.find("OSMesa library not available"), std::string::npos) << e;
  EXPECT_EQ(init.error().field, "osmesa_library");
  EXPECT_EQ(init.error().value, "libOSMesa-does-not-exist.so.99");
  EXPECT_FALSE(r.ready());
  FrameResult f = r.render(World{}, {}, FrameParams{});
  EXPECT_FALSE(f.ok);
  EXPECT_NE(f.error.find("renderer unavailable"), std::string::npos) << f.error;
  EXPECT_TRUE(f.bytes.empty());
}

TEST(RendererStart, UnsupportedGlVersionIsAClearError) {
  RendererOptions o;
  o.context.gl_major = 9;
  o.context.gl_minor = 9;
  Renderer r(o);
  const std::string e = r.init().message();
  EXPECT_NE(e.find("9.9 core profile"), std::string::npos) << e;
  EXPECT_FALSE(r.render(World{}, {}, FrameParams{}).ok);
}

}  // namespace
}  // namespace tunesim
