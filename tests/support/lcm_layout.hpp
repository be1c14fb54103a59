#pragma once
// Byte offsets of fields in an LCM encoding, computed from the schema (msgs/*.lcm) and the
// bytes, so tests that corrupt one field keep pointing at it when fields are added.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "msgs/lcm_schema.hpp"

namespace tunesim::testing {

// Offset (fingerprint included) of member `name` of `type` in `bytes`: walks the members before
// it — primitives, fixed-size arrays of primitives, and strings (their length fields read from
// the bytes). nullopt when a member before it is a struct or a variable-size array, or the bytes
// end first.
inline std::optional<size_t> lcm_member_offset(const std::string& type, const std::string& name,
                                               const std::vector<uint8_t>& bytes) {
  const msgs::LcmStruct* s = msgs::tunesim_schema().find(type);
  if (!s) return std::nullopt;
  size_t at = 8;
  for (const msgs::LcmMember& m : s->members) {
    if (m.name == name) return at;
    size_t count = 1;
    for (const msgs::LcmDimension& d : m.dims) {
      if (d.variable) return std::nullopt;
      count *= static_cast<size_t>(std::stoul(d.size));
    }
    const std::string& t = m.type;
    size_t each = 0;
    if (t == "int8_t" || t == "boolean" || t == "byte") each = 1;
    else if (t == "int16_t") each = 2;
    else if (t == "int32_t" || t == "float") each = 4;
    else if (t == "int64_t" || t == "double") each = 8;
    if (each > 0) {
      at += each * count;
      continue;
    }
    if (t != "string") return std::nullopt;
    for (size_t i = 0; i < count; ++i) {
      if (at + 4 > bytes.size()) return std::nullopt;
      const uint32_t len = uint32_t(bytes[at]) << 24 | uint32_t(bytes[at + 1]) << 16 | uint32_t(bytes[at + 2]) << 8 | bytes[at + 3];
      at += 4 + len;
    }
  }
  return std::nullopt;
}

}  // namespace tunesim::testing
