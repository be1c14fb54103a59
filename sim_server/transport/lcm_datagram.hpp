#pragma once
// The header of one LCM UDP datagram (LCM's wire protocol, lcm_udpm.c):
//   short message  "LC02" (0x4c433032, big-endian u32), u32 seq, channel (NUL-terminated,
//                  at most 63 chars), payload: the whole message in one datagram;
//   fragment       "LC03", u32 seq, u32 message size, u32 fragment offset, u16 fragment number,
//                  u16 fragment count, then (fragment 0 only) the channel and its NUL, data.
// parse_lcm_datagram() reads only within the given bytes; anything else is kNotLcm.
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace tunesim::transport {

constexpr uint32_t kLcmShortMagic = 0x4c433032;     // "LC02"
constexpr uint32_t kLcmFragmentMagic = 0x4c433033;  // "LC03"
constexpr size_t kLcmShortHeaderBytes = 8;          // magic, seq
constexpr size_t kLcmFragmentHeaderBytes = 20;      // magic, seq, size, offset, number, count
constexpr size_t kLcmMaxChannelChars = 63;          // LCM_MAX_CHANNEL_NAME_LENGTH

struct LcmDatagram {
  enum class Kind { kNotLcm, kShort, kFragment } kind = Kind::kNotLcm;
  uint32_t seq = 0;
  std::string_view channel;  // short messages and fragment 0; empty for later fragments
  const uint8_t* payload = nullptr;  // short: the message; fragment: this fragment's data
  size_t payload_size = 0;
  uint32_t message_size = 0;  // fragment: the whole message's size
  uint16_t fragment_no = 0, fragment_count = 0;
};

// kNotLcm for a wrong magic, a header cut short, or a channel that is empty, longer than 63
// chars or not NUL-terminated within the datagram.
LcmDatagram parse_lcm_datagram(const uint8_t* data, size_t size);

}  // namespace tunesim::transport
