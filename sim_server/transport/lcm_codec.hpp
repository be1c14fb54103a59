#pragma once
// Typed encode / decode of lcm-gen message types to and from bus bytes. decode never throws:
// truncated, oversized or corrupt bytes (including absurd array counts) give false.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "sim_server/transport/bus.hpp"

namespace tunesim::transport {

template <class T>
std::vector<uint8_t> encode_message(const T& msg) {
  std::vector<uint8_t> bytes(static_cast<size_t>(msg.getEncodedSize()));
  msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

// True when bytes hold exactly one well-formed T (fingerprint, every field, no trailing bytes).
template <class T>
bool decode_message(const uint8_t* data, size_t size, T& out) {
  if (data == nullptr || size < 8 || size > static_cast<size_t>(INT32_MAX)) return false;
  try {
    const int n = out.decode(data, 0, static_cast<int>(size));
    return n == static_cast<int>(size);
  } catch (...) {  // bad_alloc / length_error from negative or absurd lengths
    return false;
  }
}
template <class T>
bool decode_message(const ReceivedMessage& m, T& out) {
  return decode_message(m.data, m.size, out);
}

template <class T>
std::string publish_message(Bus& bus, std::string_view channel, const T& msg) {
  const std::vector<uint8_t> bytes = encode_message(msg);
  return bus.publish(channel, bytes.data(), bytes.size());
}

}  // namespace tunesim::transport
