#include "sim_server/render/render_wire.hpp"

#include <cmath>
#include <optional>

#include "sim_server/replay/byte_io.hpp"
#include "sim_server/replay/world_processors.hpp"

namespace tunesim::render_wire {
namespace {

// Appends the header with a placeholder length; finish() writes the body's length into it.
size_t begin(MessageType type, std::vector<uint8_t>& out) {
  const size_t at = out.size();
  out.push_back(static_cast<uint8_t>(type));
  out.insert(out.end(), 4, 0);
  return at;
}
void finish(size_t at, std::vector<uint8_t>& out) {
  const uint32_t n = static_cast<uint32_t>(out.size() - at - kHeaderBytes);
  for (int i = 0; i < 4; ++i) out[at + 1 + i] = static_cast<uint8_t>(n >> (8 * i));
}

void put_bytes(ByteWriter& w, std::span<const uint8_t> b) {
  w.put<uint32_t>(static_cast<uint32_t>(b.size()));
  w.bytes(b.data(), b.size());
}

void put_vec3(ByteWriter& w, const Vec3& v) {
  for (int i = 0; i < 3; ++i) w.put<double>(v[i]);
}

void put_params(ByteWriter& w, const FrameParams& p) {
  w.put<int32_t>(p.width);
  w.put<int32_t>(p.height);
  w.put<uint8_t>(static_cast<uint8_t>(p.camera));
  w.put<uint8_t>(static_cast<uint8_t>(p.format));
  w.put<double>(p.orbit_angle_rad);
  put_vec3(w, p.eye_m);
  put_vec3(w, p.target_m);
  w.put<uint8_t>(p.hud);
  w.put<uint8_t>(p.legend);
  w.put<double>(p.camera_distance_m);
  w.put<double>(p.camera_height_m);
}

// Reads a body; every getter records the first failure, so a decoder checks once at the end.
struct Body {
  explicit Body(std::span<const uint8_t> b) : r(b.data(), b.size(), 0) {}
  ByteReader r;
  std::optional<Error> error;

  bool ok() const { return !error && r.error().empty(); }
  void fail(Error why) {
    if (!error) error = std::move(why);
  }
  template <class T>
  T get(const char* field) {
    T v{};
    r.get(v, field);
    return v;
  }
  bool flag(const char* field) {
    const uint8_t b = get<uint8_t>(field);
    if (b > 1) fail(Error{std::string(field) + " = " + std::to_string(b) + " is not a bool (0 or 1)", field, std::to_string(b), "0 or 1"});
    return b == 1;
  }
  std::string text(const char* field, uint32_t max_len) {
    std::string s;
    r.str(s, field, max_len);
    return s;
  }
  void bytes(const char* field, uint32_t max_len, std::vector<uint8_t>& out) {
    const uint32_t n = get<uint32_t>(field);
    if (!ok()) return;
    if (n > max_len)
      return fail(Error{std::string(field) + ": length " + std::to_string(n) + " exceeds " + std::to_string(max_len), field,
                        std::to_string(n), "[0, " + std::to_string(max_len) + "]"});
    const uint8_t* p = r.take(n, field);
    if (p) out.assign(p, p + n);
  }
  Vec3 vec3(const char* field) {
    Vec3 v;
    for (int i = 0; i < 3; ++i) v[i] = get<double>(field);
    return v;
  }
  // An enum stored as one byte, checked against its last value: `fallback` when out of range.
  template <typename E>
  E enum_byte(const char* field, E last, E fallback) {
    const uint8_t v = get<uint8_t>(field);
    if (v > static_cast<uint8_t>(last)) {
      const std::string range = "[0, " + std::to_string(static_cast<uint8_t>(last)) + "]";
      fail(Error{std::string(field) + " = " + std::to_string(v) + " is outside the allowed range " + range, field,
                 std::to_string(v), range});
      return fallback;
    }
    return static_cast<E>(v);
  }
  // Ok when every field was read and nothing is left over; the message starts with what.
  Result<void> end(const char* what) {
    if (!r.error().empty()) return tunesim::error(std::string(what) + ": " + r.error());
    if (error) return Error{std::string(what) + ": " + error->message, error->field, error->value, error->range};
    if (r.remaining() != 0)
      return tunesim::error(std::string(what) + ": " + std::to_string(r.remaining()) + " bytes after the last field");
    return {};
  }
};

FrameParams get_params(Body& b) {
  FrameParams p;
  p.width = b.get<int32_t>("params.width");
  p.height = b.get<int32_t>("params.height");
  p.camera = b.enum_byte("params.camera", CameraKind::Free, p.camera);
  p.format = b.enum_byte("params.format", FrameFormat::RawRgba, p.format);
  p.orbit_angle_rad = b.get<double>("params.orbit_angle_rad");
  p.eye_m = b.vec3("params.eye_m");
  p.target_m = b.vec3("params.target_m");
  p.hud = b.flag("params.hud");
  p.legend = b.flag("params.legend");
  p.camera_distance_m = b.get<double>("params.camera_distance_m");
  p.camera_height_m = b.get<double>("params.camera_height_m");
  return p;
}

uint32_t big_endian_u32(const uint8_t* p) {
  return (uint32_t(p[0]) << 24) | (uint32_t(p[1]) << 16) | (uint32_t(p[2]) << 8) | uint32_t(p[3]);
}

}  // namespace

void encode_setup(const Setup& m, std::vector<uint8_t>& out) {
  const size_t at = begin(MessageType::Setup, out);
  ByteWriter w(out);
  w.put<uint32_t>(m.protocol_version);
  w.put<uint64_t>(m.world_image_bytes);
  w.str(m.track_origin);
  w.str(m.track_toml);
  w.put<uint32_t>(m.max_queue_depth);
  finish(at, out);
}

void encode_ready(const Ready& m, std::vector<uint8_t>& out) {
  const size_t at = begin(MessageType::Ready, out);
  ByteWriter w(out);
  w.put<uint32_t>(m.protocol_version);
  w.put<uint64_t>(m.world_image_bytes);
  w.str(m.error.size() > kMaxErrorBytes ? m.error.substr(0, kMaxErrorBytes) : m.error);
  finish(at, out);
}

void encode_job(uint64_t request_id, const FrameParams& params, const FrameOverlay& overlay,
                std::span<const uint8_t> world_image, std::vector<uint8_t>& out) {
  const size_t at = begin(MessageType::Job, out);
  ByteWriter w(out);
  w.put<uint64_t>(request_id);
  put_params(w, params);
  w.put<uint8_t>(overlay.paused);
  w.put<uint8_t>(overlay.replaying);
  put_bytes(w, world_image);
  finish(at, out);
}

void encode_result(uint64_t request_id, const FrameResult& r, std::vector<uint8_t>& out) {
  const size_t at = begin(MessageType::Result, out);
  ByteWriter w(out);
  w.put<uint64_t>(request_id);
  w.put<uint8_t>(r.ok);
  w.str(r.error.size() > kMaxErrorBytes ? r.error.substr(0, kMaxErrorBytes) : r.error);
  w.put<uint64_t>(r.tick);
  w.put<int32_t>(r.width);
  w.put<int32_t>(r.height);
  w.put<uint8_t>(static_cast<uint8_t>(r.format));
  w.put<double>(r.render_ms);
  put_bytes(w, r.bytes);
  finish(at, out);
}

Result<void> decode_header(std::span<const uint8_t> bytes, Header& out) {
  if (bytes.size() < kHeaderBytes)
    return Error{"message header: " + std::to_string(bytes.size()) + " bytes, needs " + std::to_string(kHeaderBytes),
                 "header", std::to_string(bytes.size()), std::to_string(kHeaderBytes) + " bytes"};
  const uint8_t type = bytes[0];
  if (type < static_cast<uint8_t>(MessageType::Setup) || type > static_cast<uint8_t>(MessageType::Result))
    return Error{"message header: type = " + std::to_string(type) + " is outside the allowed range [1, 4]", "type",
                 std::to_string(type), "[1, 4]"};
  uint32_t n = 0;
  for (int i = 0; i < 4; ++i) n |= uint32_t(bytes[1 + i]) << (8 * i);
  if (n > kMaxBodyBytes) {
    const std::string range = "[0, " + std::to_string(kMaxBodyBytes) + "]";
    return Error{"message header: body length = " + std::to_string(n) + " is outside the allowed range " + range,
                 "body length", std::to_string(n), range};
  }
  out.type = static_cast<MessageType>(type);
  out.body_bytes = n;
  return {};
}

Result<void> decode_setup(std::span<const uint8_t> body, Setup& out) {
  Body b(body);
  out.protocol_version = b.get<uint32_t>("protocol_version");
  out.world_image_bytes = b.get<uint64_t>("world_image_bytes");
  out.track_origin = b.text("track_origin", kMaxErrorBytes);
  out.track_toml = b.text("track_toml", kMaxTrackBytes);
  out.max_queue_depth = b.get<uint32_t>("max_queue_depth");
  if (b.ok() && (out.max_queue_depth < 1 || out.max_queue_depth > 64))
    b.fail(Error{"max_queue_depth = " + std::to_string(out.max_queue_depth) + " is outside the allowed range [1, 64]",
                 "max_queue_depth", std::to_string(out.max_queue_depth), "[1, 64]"});
  return b.end("SETUP");
}

Result<void> decode_ready(std::span<const uint8_t> body, Ready& out) {
  Body b(body);
  out.protocol_version = b.get<uint32_t>("protocol_version");
  out.world_image_bytes = b.get<uint64_t>("world_image_bytes");
  out.error = b.text("error", kMaxErrorBytes);
  return b.end("READY");
}

Result<void> decode_job(std::span<const uint8_t> body, Job& out) {
  Body b(body);
  out.request_id = b.get<uint64_t>("request_id");
  out.params = get_params(b);
  out.overlay.paused = b.flag("overlay.paused");
  out.overlay.replaying = b.flag("overlay.replaying");
  b.bytes("world_image", kMaxBodyBytes, out.world_image);
  return b.end("JOB");
}

Result<void> decode_result(std::span<const uint8_t> body, Reply& out) {
  Body b(body);
  out.request_id = b.get<uint64_t>("request_id");
  FrameResult& r = out.result;
  r.ok = b.flag("ok");
  r.error = b.text("error", kMaxErrorBytes);
  r.tick = b.get<uint64_t>("tick");
  r.width = b.get<int32_t>("width");
  r.height = b.get<int32_t>("height");
  r.format = b.enum_byte("format", FrameFormat::RawRgba, r.format);
  r.render_ms = b.get<double>("render_ms");
  b.bytes("bytes", kMaxBodyBytes, r.bytes);
  return b.end("RESULT");
}

Result<void> check_result(const FrameResult& r, const Expected& e) {
  const FrameParams& p = e.params;
  auto size_text = [](int64_t w, int64_t h) { return std::to_string(w) + "x" + std::to_string(h); };
  if (!r.ok) {  // its tick is not used (an error FRAME carries tick -1)
    if (r.error.empty()) return Error{"an error reply without a message", "error", "", "a message"};
    if (!r.bytes.empty())
      return Error{"an error reply with " + std::to_string(r.bytes.size()) + " frame bytes", "bytes",
                   std::to_string(r.bytes.size()), "0"};
    return {};
  }
  if (r.tick != e.tick)
    return Error{"tick = " + std::to_string(r.tick) + ", the request was for tick " + std::to_string(e.tick), "tick",
                 std::to_string(r.tick), std::to_string(e.tick)};
  if (r.width != p.width || r.height != p.height)
    return Error{"size = " + size_text(r.width, r.height) + ", asked " + size_text(p.width, p.height), "size",
                 size_text(r.width, r.height), size_text(p.width, p.height)};
  if (p.width < 1 || p.width > kMaxFrameWidth || p.height < 1 || p.height > kMaxFrameHeight) {
    const std::string range = "[1, " + std::to_string(kMaxFrameWidth) + "]x[1, " + std::to_string(kMaxFrameHeight) + "]";
    return Error{"asked size " + size_text(p.width, p.height) + " is outside " + range, "params.size",
                 size_text(p.width, p.height), range};
  }
  if (r.format != p.format)
    return Error{"format = " + std::to_string(int(r.format)) + ", asked " + std::to_string(int(p.format)), "format",
                 std::to_string(int(r.format)), std::to_string(int(p.format))};
  if (!std::isfinite(r.render_ms) || r.render_ms < 0 || r.render_ms > 1e7)
    return Error{"render_ms = " + std::to_string(r.render_ms) + " is outside the allowed range [0, 1e7]", "render_ms",
                 std::to_string(r.render_ms), "[0, 1e7]"};
  const size_t rgba = size_t(p.width) * size_t(p.height) * 4;
  if (r.format == FrameFormat::RawRgba) {
    if (r.bytes.size() != rgba)
      return Error{"bytes = " + std::to_string(r.bytes.size()) + ", a raw frame of that size has " + std::to_string(rgba),
                   "bytes", std::to_string(r.bytes.size()), std::to_string(rgba)};
    return {};
  }
  // PNG: signature, then IHDR (length 13) with width and height (big-endian).
  static constexpr uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  constexpr size_t kIhdrEnd = 8 + 4 + 4 + 8;
  if (r.bytes.size() < kIhdrEnd || r.bytes.size() > rgba + kPngSlackBytes) {
    const std::string range = "[" + std::to_string(kIhdrEnd) + ", " + std::to_string(rgba + kPngSlackBytes) + "]";
    return Error{"PNG bytes = " + std::to_string(r.bytes.size()) + " is outside the allowed range " + range, "bytes",
                 std::to_string(r.bytes.size()), range};
  }
  const uint8_t* b = r.bytes.data();
  for (int i = 0; i < 8; ++i)
    if (b[i] != kSignature[i]) return Error{"PNG bytes do not start with the PNG signature", "bytes", "", ""};
  if (big_endian_u32(b + 8) != 13 || b[12] != 'I' || b[13] != 'H' || b[14] != 'D' || b[15] != 'R')
    return Error{"PNG bytes do not start with an IHDR chunk", "bytes", "", ""};
  const uint32_t w = big_endian_u32(b + 16), h = big_endian_u32(b + 20);
  if (w != uint32_t(p.width) || h != uint32_t(p.height))
    return Error{"PNG header size = " + size_text(w, h) + ", asked " + size_text(p.width, p.height), "PNG header size",
                 size_text(w, h), size_text(p.width, p.height)};
  return {};
}

WorldImage::WorldImage() {
  register_world_processors(registry_);
  bytes_ = registry_.total_bytes();
}

void WorldImage::save(const World& world, std::vector<uint8_t>& out) const {
  for (size_t i = 0; i < registry_.size(); ++i) registry_.at(i).save(world, out);
}

Result<void> WorldImage::load(std::span<const uint8_t> image, World& world) const {
  if (image.size() != bytes_)
    return Error{"world image = " + std::to_string(image.size()) + " bytes, this build's is " + std::to_string(bytes_),
                 "world image", std::to_string(image.size()), std::to_string(bytes_) + " bytes"};
  size_t at = 0;
  for (size_t i = 0; i < registry_.size(); ++i) {
    const size_t n = registry_.at(i).byte_size();
    if (auto loaded = registry_.at(i).load(image.subspan(at, n), world); !loaded) return loaded.error();
    at += n;
  }
  return {};
}

}  // namespace tunesim::render_wire
