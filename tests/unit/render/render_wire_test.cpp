// render_wire: the daemon <-> renderer messages round-trip every field, the world image restores
// the world bit for bit, and check_result refuses each way a result can differ from its request.
#include "sim_server/render/render_wire.hpp"

#include <cstring>

#include <gtest/gtest.h>

#include "render_fixture.hpp"
#include "sim_server/replay/snapshot.hpp"
#include "sim_server/replay/world_processors.hpp"

namespace tunesim {
namespace {

namespace rw = render_wire;

std::span<const uint8_t> body_of(const std::vector<uint8_t>& m) {
  rw::Header h;
  EXPECT_EQ(rw::decode_header(m, h).message(), "");
  EXPECT_EQ(h.body_bytes + rw::kHeaderBytes, m.size());
  return std::span<const uint8_t>(m).subspan(rw::kHeaderBytes);
}

TEST(RenderWire, AJobCarriesEveryFrameParameterAndTheWorldBitForBit) {
  const Track track = test::load_gym();
  World w = test::driven_world(track, 1500);  // moving, trails filled, counters non-zero
  FrameParams p;
  p.width = 321;
  p.height = 123;
  p.camera = CameraKind::Orbit;
  p.format = FrameFormat::RawRgba;
  p.orbit_angle_rad = -1.25;
  p.eye_m = Vec3(1.5, -2.5, 3.25);
  p.target_m = Vec3(-4, 5.5, 0.125);
  p.hud = false;
  p.legend = true;
  p.camera_distance_m = 17.5;
  p.camera_height_m = 2.75;
  FrameOverlay o;
  o.paused = true;
  o.replaying = true;
  const rw::WorldImage image;
  std::vector<uint8_t> world_bytes, m;
  image.save(w, world_bytes);
  ASSERT_EQ(world_bytes.size(), image.bytes());
  rw::encode_job(77, p, o, world_bytes, m);
  rw::Job j;
  ASSERT_EQ(rw::decode_job(body_of(m), j).message(), "");
  EXPECT_EQ(j.request_id, 77u);
  EXPECT_EQ(j.params.width, 321);
  EXPECT_EQ(j.params.height, 123);
  EXPECT_EQ(j.params.camera, CameraKind::Orbit);
  EXPECT_EQ(j.params.format, FrameFormat::RawRgba);
  EXPECT_EQ(j.params.orbit_angle_rad, -1.25);
  EXPECT_EQ(j.params.eye_m, Vec3(1.5, -2.5, 3.25));
  EXPECT_EQ(j.params.target_m, Vec3(-4, 5.5, 0.125));
  EXPECT_FALSE(j.params.hud);
  EXPECT_TRUE(j.params.legend);
  EXPECT_EQ(j.params.camera_distance_m, 17.5);
  EXPECT_EQ(j.params.camera_height_m, 2.75);
  EXPECT_TRUE(j.overlay.paused);
  EXPECT_TRUE(j.overlay.replaying);

  World back;  // a fresh world: everything must come from the image
  ASSERT_EQ(image.load(j.world_image, back).message(), "");
  // An image of another size is refused, naming the sizes.
  const auto short_image = image.load(std::span<const uint8_t>(j.world_image).first(10), back);
  ASSERT_FALSE(short_image);
  EXPECT_NE(short_image.error().message.find("world image = 10 bytes"), std::string::npos);
  EXPECT_EQ(short_image.error().field, "world image");
  EXPECT_EQ(short_image.error().value, "10");
  SnapshotRegistry registry;
  register_world_processors(registry);
  Snapshot a, b;
  take_snapshot(registry, w, a);
  take_snapshot(registry, back, b);
  EXPECT_EQ(a.bytes, b.bytes);
  EXPECT_EQ(back.tick, 1500u);
  EXPECT_EQ(std::memcmp(&back.car.chassis.position_m, &w.car.chassis.position_m, sizeof(Vec3)), 0);
}

TEST(RenderWire, AResultRoundTripsAndTruncatedOrPaddedBodiesAreRefused) {
  FrameResult r;
  r.ok = true;
  r.tick = 42;
  r.width = 16;
  r.height = 16;
  r.format = FrameFormat::RawRgba;
  r.render_ms = 3.5;
  r.bytes.assign(16 * 16 * 4, 7);
  std::vector<uint8_t> m;
  rw::encode_result(9, r, m);
  rw::Reply back;
  ASSERT_EQ(rw::decode_result(body_of(m), back).message(), "");
  EXPECT_EQ(back.request_id, 9u);
  EXPECT_EQ(back.result.tick, 42u);
  EXPECT_EQ(back.result.bytes, r.bytes);
  EXPECT_EQ(back.result.render_ms, 3.5);
  auto body = body_of(m);
  rw::Reply x;
  EXPECT_NE(rw::decode_result(body.first(body.size() - 1), x).message(), "");
  std::vector<uint8_t> padded(body.begin(), body.end());
  padded.push_back(0);
  EXPECT_NE(rw::decode_result(padded, x).message().find("1 bytes after the last field"), std::string::npos);
  // ok is a bool byte: 2 is refused, naming the field.
  std::vector<uint8_t> bad_ok(body.begin(), body.end());
  bad_ok[8] = 2;
  const auto bad = rw::decode_result(bad_ok, x);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().message.find("RESULT: ok = 2"), std::string::npos);
  EXPECT_EQ(bad.error().field, "ok");
  EXPECT_EQ(bad.error().value, "2");
  EXPECT_EQ(bad.error().range, "0 or 1");
}

TEST(RenderWire, HeadersOfUnknownTypeOrOverlongBodiesAreRefused) {
  rw::Header h;
  const uint8_t unknown[5] = {9, 0, 0, 0, 0};
  const auto type = rw::decode_header(unknown, h);
  ASSERT_FALSE(type);
  EXPECT_NE(type.error().message.find("type = 9"), std::string::npos);
  EXPECT_EQ(type.error().field, "type");
  EXPECT_EQ(type.error().value, "9");
  EXPECT_EQ(type.error().range, "[1, 4]");
  const uint8_t huge[5] = {4, 0xff, 0xff, 0xff, 0xff};
  const auto length = rw::decode_header(huge, h);
  ASSERT_FALSE(length);
  EXPECT_NE(length.error().message.find("body length = 4294967295"), std::string::npos);
  EXPECT_EQ(length.error().value, "4294967295");
  EXPECT_EQ(length.error().range, "[0, " + std::to_string(rw::kMaxBodyBytes) + "]");
  const uint8_t shorter[3] = {4, 0, 0};
  EXPECT_NE(rw::decode_header(shorter, h).message(), "");
}

TEST(RenderWire, CheckResultHoldsAFrameToWhatWasAsked) {
  rw::Expected e;
  e.tick = 10;
  e.params.width = 16;
  e.params.height = 8;
  e.params.format = FrameFormat::RawRgba;
  FrameResult good;
  good.ok = true;
  good.tick = 10;
  good.width = 16;
  good.height = 8;
  good.format = FrameFormat::RawRgba;
  good.bytes.assign(16 * 8 * 4, 0);
  EXPECT_EQ(rw::check_result(good, e).message(), "");

  // field: the Error's field, when the check names one.
  auto refused = [&](FrameResult r, const char* what, const char* field = nullptr, const char* value = nullptr) {
    const auto checked = rw::check_result(r, e);
    ASSERT_FALSE(checked) << "should be refused: " << what;
    const std::string why = checked.error().message;
    EXPECT_NE(why.find(what), std::string::npos) << "'" << why << "' should name " << what;
    if (field) {
      EXPECT_EQ(checked.error().field, field) << why;
    }
    if (value) {
      EXPECT_EQ(checked.error().value, value) << why;
    }
  };
  FrameResult r = good;
  r.tick = 11;
  refused(r, "tick = 11", "tick", "11");
  r = good;
  r.width = 32;
  refused(r, "size = 32x8", "size", "32x8");
  r = good;
  r.format = FrameFormat::Png;
  refused(r, "format", "format", "0");
  r = good;
  r.bytes.pop_back();
  refused(r, "bytes = 511", "bytes", "511");
  r = good;
  r.render_ms = -1;
  refused(r, "render_ms", "render_ms");
  r = FrameResult{};
  refused(r, "without a message");
  r.error = "no";
  r.bytes = {1};
  refused(r, "with 1 frame bytes");

  // PNG: signature and the IHDR's size are checked, not only the length.
  e.params.format = FrameFormat::Png;
  const uint8_t png16x8[24] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, 0, 13, 'I', 'H', 'D', 'R',
                               0, 0, 0, 16, 0, 0, 0, 8};
  FrameResult p = good;
  p.format = FrameFormat::Png;
  p.bytes.assign(png16x8, png16x8 + 24);
  EXPECT_EQ(rw::check_result(p, e).message(), "");
  FrameResult q = p;
  q.bytes[1] = 'Q';
  refused(q, "signature");
  q = p;
  q.bytes[23] = 9;
  refused(q, "PNG header size = 16x9", "PNG header size", "16x9");
  q = p;
  q.bytes.resize(16 * 8 * 4 + rw::kPngSlackBytes + 1);
  refused(q, "PNG bytes =");
}

}  // namespace
}  // namespace tunesim
