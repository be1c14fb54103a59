#pragma once
// Typed encode / decode of lcm-gen message types to and from bus bytes. decode never throws:
// truncated, oversized or corrupt bytes (including absurd array counts) give an Error.
// Every decode of received bytes goes through decode_message: the generated decoders trust
// their length fields (a string length of 0x80000000 makes them copy 2 GiB; an array count
// makes them allocate before checking), so the encoding is walked against the schema first
// (msgs/lcm_schema.hpp: fingerprint, each string and array length against the bytes left and
// the schema's limit) and the generated code only ever sees well-formed bytes.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "msgs/lcm_schema.hpp"
#include "sim_server/transport/bus.hpp"
#include "sim_server/util/result.hpp"

namespace tunesim::transport {

template <class T>
std::vector<uint8_t> encode_message(const T& msg) {
  std::vector<uint8_t> bytes(static_cast<size_t>(msg.getEncodedSize()));
  msg.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  return bytes;
}

// Fills out when bytes hold exactly one well-formed T (fingerprint, every field, no trailing
// bytes); else the Error says which field and value made it malformed, and out may be partly
// written. Result<void> filling the caller's T, not Result<T>: lcm-gen types keep their fixed
// arrays inline (auth_tag[32], the wheels of state_t), which a move copies, so Result<T> would add
// a copy of every received message on the receive threads; the caller also keeps choosing where
// the message lives (a reused member, a stack object).
template <class T>
Result<void> decode_message(const uint8_t* data, size_t size, T& out) {
  if (data == nullptr || size < 8 || size > static_cast<size_t>(INT32_MAX))
    return error(std::to_string(size) + " bytes: outside [8, 2^31)");
  static const int type_index = msgs::tunesim_schema().type_index(T::getTypeName());
  if (auto checked = msgs::tunesim_schema().check_index(type_index, data, size); !checked) return checked;
  try {
    if (out.decode(data, 0, static_cast<int>(size)) != static_cast<int>(size))
      return error("generated decoder rejected the bytes");
    return {};
  } catch (...) {  // bad_alloc: the check bounds every length, so this is memory exhaustion
    return error("out of memory while decoding");
  }
}
template <class T>
Result<void> decode_message(const ReceivedMessage& m, T& out) {
  return decode_message(m.data, m.size, out);
}

// Encodes and publishes msg; the error says why the bus refused it.
template <class T>
Result<void> publish_message(Bus& bus, std::string_view channel, const T& msg) {
  const std::vector<uint8_t> bytes = encode_message(msg);
  return bus.publish(channel, bytes.data(), bytes.size());
}

}  // namespace tunesim::transport
