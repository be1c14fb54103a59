#pragma once
// The messages between the daemon and its renderer process (tunesim-renderer), over a stream
// socketpair. Each message: u8 type, u32 body length (little-endian), body. Bodies are
// little-endian fields in the order below; strings and byte arrays carry a u32 length first.
//   daemon -> renderer  SETUP  protocol version, world image size, track origin, track TOML, queue
//                              depth, autogroup nice
//   renderer -> daemon  READY  protocol version, world image size, error (empty = renderer up)
//   daemon -> renderer  JOB    request id, FrameParams, FrameOverlay, world image
//   renderer -> daemon  RESULT request id, FrameResult
// The world image is the replay snapshot of every registered component (for_each_field order,
// register_world_processors), so nothing here restates the world's fields.
//
// The daemon treats the renderer as untrusted: every decoder checks lengths before it reads,
// and check_result() holds a RESULT to what was asked (size, format, tick, byte counts, PNG
// header) before any byte of it leaves the daemon.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "sim_server/render/frame_service.hpp"
#include "sim_server/replay/snapshot_processor.hpp"
#include "sim_server/util/result.hpp"

namespace tunesim::render_wire {

constexpr uint32_t kProtocolVersion = 2;
constexpr size_t kHeaderBytes = 5;
// Largest body: a raw 1920x1080 RGBA frame (8,294,400 bytes) plus its fields, with room.
constexpr uint32_t kMaxBodyBytes = 9u << 20;
constexpr uint32_t kMaxErrorBytes = 4096;
constexpr uint32_t kMaxTrackBytes = 4u << 20;
// A PNG of w x h RGB pixels is at most its raw RGB rows plus zlib's and PNG's overhead, well under
// w * h * 4 + this.
constexpr size_t kPngSlackBytes = 65536;

enum class MessageType : uint8_t { Setup = 1, Ready = 2, Job = 3, Result = 4 };

struct Header {
  MessageType type = MessageType::Setup;
  uint32_t body_bytes = 0;
};

struct Setup {
  uint32_t protocol_version = kProtocolVersion;
  uint64_t world_image_bytes = 0;
  std::string track_origin;  // for error messages (the track file's name)
  std::string track_toml;
  uint32_t max_queue_depth = 8;  // [1, 64]
};

struct Ready {
  uint32_t protocol_version = kProtocolVersion;
  uint64_t world_image_bytes = 0;
  std::string error;  // empty: renderer up and serving
};

struct Job {
  uint64_t request_id = 0;
  FrameParams params;
  FrameOverlay overlay;
  std::vector<uint8_t> world_image;
};

struct Reply {
  uint64_t request_id = 0;
  FrameResult result;
};

// Whole messages (header + body) appended to out.
void encode_setup(const Setup& m, std::vector<uint8_t>& out);
void encode_ready(const Ready& m, std::vector<uint8_t>& out);
void encode_job(uint64_t request_id, const FrameParams& params, const FrameOverlay& overlay,
                std::span<const uint8_t> world_image, std::vector<uint8_t>& out);
void encode_result(uint64_t request_id, const FrameResult& r, std::vector<uint8_t>& out);

// Decoders: the Error says what is wrong (message, field, value, allowed range). A body must be
// consumed exactly.
Result<void> decode_header(std::span<const uint8_t> bytes, Header& out);
Result<void> decode_setup(std::span<const uint8_t> body, Setup& out);
Result<void> decode_ready(std::span<const uint8_t> body, Ready& out);
Result<void> decode_job(std::span<const uint8_t> body, Job& out);
Result<void> decode_result(std::span<const uint8_t> body, Reply& out);

// What the daemon asked for, to hold a RESULT to it.
struct Expected {
  uint64_t tick = 0;
  FrameParams params;
};
// Ok when r answers e: an error reply with a message (and no bytes), or a frame of the asked
// size, format and tick whose bytes are width * height * 4 (RGBA) or a PNG whose header says that size.
Result<void> check_result(const FrameResult& r, const Expected& e);

// The world as bytes: every registered snapshot component's image, back to back.
class WorldImage {
 public:
  WorldImage();
  size_t bytes() const { return bytes_; }
  void save(const World& world, std::vector<uint8_t>& out) const;  // appends bytes() bytes
  // The Error names the component and why (size, a bool byte not 0 / 1).
  Result<void> load(std::span<const uint8_t> image, World& world) const;

 private:
  SnapshotRegistry registry_;
  size_t bytes_ = 0;
};

}  // namespace tunesim::render_wire
