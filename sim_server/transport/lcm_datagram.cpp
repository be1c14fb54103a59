#include "sim_server/transport/lcm_datagram.hpp"

#include <cstring>

namespace tunesim::transport {

namespace {
uint32_t be32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | uint32_t{p[3]};
}
uint16_t be16(const uint8_t* p) { return static_cast<uint16_t>((p[0] << 8) | p[1]); }

// The channel starting at p (n bytes left): its length, or 0 when invalid.
size_t channel_length(const uint8_t* p, size_t n) {
  const size_t limit = n < kLcmMaxChannelChars + 1 ? n : kLcmMaxChannelChars + 1;
  const void* nul = std::memchr(p, 0, limit);
  if (!nul) return 0;
  return static_cast<size_t>(static_cast<const uint8_t*>(nul) - p);
}
}  // namespace

LcmDatagram parse_lcm_datagram(const uint8_t* data, size_t size) {
  LcmDatagram d;
  if (!data || size < kLcmShortHeaderBytes) return d;
  const uint32_t magic = be32(data);
  if (magic == kLcmShortMagic) {
    const size_t n = channel_length(data + kLcmShortHeaderBytes, size - kLcmShortHeaderBytes);
    if (n == 0) return d;
    d.kind = LcmDatagram::Kind::kShort;
    d.seq = be32(data + 4);
    d.channel = std::string_view(reinterpret_cast<const char*>(data + kLcmShortHeaderBytes), n);
    d.payload = data + kLcmShortHeaderBytes + n + 1;
    d.payload_size = size - kLcmShortHeaderBytes - n - 1;
    return d;
  }
  if (magic != kLcmFragmentMagic || size < kLcmFragmentHeaderBytes) return d;
  d.seq = be32(data + 4);
  d.message_size = be32(data + 8);
  d.fragment_no = be16(data + 16);
  d.fragment_count = be16(data + 18);
  if (d.fragment_count == 0 || d.fragment_no >= d.fragment_count) return LcmDatagram{};
  size_t at = kLcmFragmentHeaderBytes;
  if (d.fragment_no == 0) {
    const size_t n = channel_length(data + at, size - at);
    if (n == 0) return LcmDatagram{};
    d.channel = std::string_view(reinterpret_cast<const char*>(data + at), n);
    at += n + 1;
  }
  d.kind = LcmDatagram::Kind::kFragment;
  d.payload = data + at;
  d.payload_size = size - at;
  return d;
}

}  // namespace tunesim::transport
