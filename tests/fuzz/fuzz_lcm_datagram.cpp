// libFuzzer harness: the LCM datagram header parser of the daemon's batched control reader
// (sim_server/transport/lcm_datagram.hpp). What it accepts must lie within the input: a
// channel of 1..63 chars without NUL, followed by its NUL, and a payload that ends at the end.
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "sim_server/transport/lcm_datagram.hpp"

using tunesim::transport::LcmDatagram;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const LcmDatagram d = tunesim::transport::parse_lcm_datagram(data, size);
  if (d.kind == LcmDatagram::Kind::kNotLcm) return 0;
  const uint8_t* end = data + size;
  if (d.payload < data || d.payload > end || d.payload + d.payload_size != end) std::abort();
  const bool named = d.kind == LcmDatagram::Kind::kShort || d.fragment_no == 0;
  if (named != !d.channel.empty()) std::abort();
  if (named) {
    const auto* ch = reinterpret_cast<const uint8_t*>(d.channel.data());
    if (d.channel.size() > tunesim::transport::kLcmMaxChannelChars || ch < data || ch + d.channel.size() >= end) std::abort();
    if (std::memchr(ch, 0, d.channel.size()) != nullptr || ch[d.channel.size()] != 0) std::abort();
    if (ch + d.channel.size() + 1 != d.payload) std::abort();
  }
  if (d.kind == LcmDatagram::Kind::kFragment && d.fragment_no >= d.fragment_count) std::abort();
  return 0;
}
