// libFuzzer harness: what the daemon reads from its renderer process (render_wire.hpp), a stream
// of messages. The first input byte picks what was asked (size, format, tick); the rest is read as
// the daemon's receiver does: header, body, READY or RESULT decoded, RESULT held to the request
// by check_result. What check_result accepts must be a frame the daemon can publish as it is:
// the asked size and format, RGBA bytes of exactly w*h*4, or PNG bytes within bounds that start
// with the signature. Accepted messages re-encode to the same bytes. The renderer's own decoders
// (SETUP, JOB) read the same bodies, for coverage.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>
#include <vector>

#include "sim_server/render/render_wire.hpp"

namespace rw = tunesim::render_wire;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const tunesim::FrameParams kAsked[4] = {
      [] { tunesim::FrameParams p; p.width = 16; p.height = 16; p.format = tunesim::FrameFormat::RawRgba; return p; }(),
      [] { tunesim::FrameParams p; p.width = 16; p.height = 16; return p; }(),
      [] { tunesim::FrameParams p; return p; }(),
      [] { tunesim::FrameParams p; p.width = 1920; p.height = 1080; p.format = tunesim::FrameFormat::RawRgba; return p; }(),
  };
  rw::Expected expected;
  expected.params = kAsked[data[0] & 3];
  expected.tick = data[0] >> 2;
  std::span<const uint8_t> in(data + 1, size - 1);
  while (in.size() >= rw::kHeaderBytes) {
    rw::Header h;
    if (!rw::decode_header(in.first(rw::kHeaderBytes), h)) return 0;
    if (h.body_bytes > rw::kMaxBodyBytes) std::abort();
    in = in.subspan(rw::kHeaderBytes);
    if (in.size() < h.body_bytes) return 0;
    const std::span<const uint8_t> body = in.first(h.body_bytes);
    in = in.subspan(h.body_bytes);
    std::vector<uint8_t> again;
    if (h.type == rw::MessageType::Ready) {
      rw::Ready ready;
      if (rw::decode_ready(body, ready)) {
        if (ready.error.size() > rw::kMaxErrorBytes) std::abort();
        rw::encode_ready(ready, again);
      }
    } else if (h.type == rw::MessageType::Result) {
      rw::Reply reply;
      if (!rw::decode_result(body, reply)) continue;
      if (reply.result.error.size() > rw::kMaxErrorBytes) std::abort();
      rw::encode_result(reply.request_id, reply.result, again);
      if (rw::check_result(reply.result, expected) && reply.result.ok) {
        const tunesim::FrameResult& r = reply.result;
        const tunesim::FrameParams& p = expected.params;
        const size_t rgba = size_t(p.width) * size_t(p.height) * 4;
        if (r.width != p.width || r.height != p.height || r.format != p.format || r.tick != expected.tick) std::abort();
        if (r.format == tunesim::FrameFormat::RawRgba && r.bytes.size() != rgba) std::abort();
        if (r.format == tunesim::FrameFormat::Png &&
            (r.bytes.size() < 24 || r.bytes.size() > rgba + rw::kPngSlackBytes || r.bytes[1] != 'P'))
          std::abort();
      }
    } else {
      rw::Setup setup;
      rw::Job job;
      if (h.type == rw::MessageType::Setup && rw::decode_setup(body, setup)) rw::encode_setup(setup, again);
      if (h.type == rw::MessageType::Job && rw::decode_job(body, job))
        rw::encode_job(job.request_id, job.params, job.overlay, job.world_image, again);
    }
    // What decoded re-encodes to the very bytes it came from.
    if (!again.empty() && (again.size() != rw::kHeaderBytes + body.size() ||
                           std::memcmp(again.data() + rw::kHeaderBytes, body.data(), body.size()) != 0))
      std::abort();
  }
  return 0;
}
