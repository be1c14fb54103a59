#pragma once
// Run-time model of LCM type definitions (*.lcm text): parses the schemas, computes each type's
// fingerprint exactly as lcm-gen does, checks that encoded bytes are well formed before the
// generated decoder touches them (check), and decodes them into JSON by field name (decode).
// Lets `tunesim spy` name and decode every channel without code generated per type, and gives
// every decode of received bytes one checked path (sim_server/transport/lcm_codec.hpp).
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim_server/util/result.hpp"

namespace tunesim::msgs {

struct LcmDimension {
  bool variable = false;  // true: size is the value of an earlier integer member
  std::string size;       // as written: "3" or a member name
};

struct LcmMember {
  std::string type;  // primitive name (int32_t, double, string, ...) or a struct's full name
  std::string name;
  std::vector<LcmDimension> dims;
  // The schema's limit from the member's comment, -1 when none: for an integer member, the
  // largest value ("[0, 16]", "[0, 1920*1080*4]", "at most 64"); for a string, the most
  // characters ("1..64 chars"). check() enforces it on array sizes and strings.
  int64_t max_value = -1;
};

struct LcmConstant {
  std::string type, name, value;
};

struct LcmStruct {
  std::string package;    // may be empty
  std::string name;       // short name, e.g. state_t
  std::string full_name;  // package.name
  std::vector<LcmMember> members;
  std::vector<LcmConstant> constants;
  int64_t base_hash = 0;  // lcm-gen's per-struct hash before nesting
};

bool lcm_is_primitive(const std::string& type);

class LcmSchema {
 public:
  // Parses one .lcm file's text; returns an error naming the origin and line, or empty.
  std::string add_text(const std::string& text, const std::string& origin);
  // Resolves nested type names and computes fingerprints; error names the unknown type.
  std::string finish();

  const std::map<std::string, LcmStruct>& structs() const { return structs_; }
  // The fingerprint an encoded message of this type starts with (8 bytes, big endian).
  std::optional<uint64_t> fingerprint(const std::string& full_name) const;
  // Type whose fingerprint matches the first 8 bytes of data, if any.
  const LcmStruct* find_by_fingerprint(uint64_t fp) const;
  const LcmStruct* find(const std::string& name) const;  // full or short name

  // True when data holds exactly one well-formed message of the named type (full or short name):
  // its fingerprint, every string length (>= 1, within the remaining bytes and the schema's
  // limit; NUL-terminated, no NUL inside), every array size (>= 0, within the schema's limit, and the elements fit in the
  // remaining bytes), no trailing bytes. Never reads outside [data, data + size) and never
  // allocates in proportion to a length field. The error names the field and the value (and
  // in Error::field / value / range, for a length or size out of its range).
  Result<void> check(const std::string& type_name, const uint8_t* data, size_t size) const;
  // Index for check_index (-1 when unknown); resolve once, check many times.
  int type_index(const std::string& type_name) const;
  Result<void> check_index(int type_index, const uint8_t* data, size_t size) const;

  // Decodes a whole encoded message (fingerprint first); *type_name (may be null) gets its type
  // once the fingerprint is known. The error says what went wrong (unknown fingerprint,
  // truncated at byte N, trailing bytes). Byte arrays longer than max_bytes_shown are
  // summarised as {"bytes": n}.
  Result<nlohmann::ordered_json> decode(const uint8_t* data, size_t size, std::string* type_name,
                                        size_t max_bytes_shown = 64) const;

 private:
  uint64_t compute_hash(const std::string& full_name, std::vector<std::string>& parents) const;
  std::string compile();

 public:
  // check()'s precompiled form of one struct (indices, so the schema stays copyable).
  struct Compiled {
    enum Kind : uint8_t { I8, I16, I32, I64, F32, F64, STR, BOOL, BYTE, STRUCT };
    struct Dim {
      int64_t fixed = -1;  // fixed size, or -1: the value in slot
      int slot = -1;
    };
    struct Member {
      Kind kind = I8;
      int sub = -1;       // STRUCT: index into compiled_
      int slot = -1;      // integer that sizes a later array: where check() keeps its value
      int64_t max_value = -1;
      std::vector<Dim> dims;
      std::string name;
    };
    std::string full_name;
    uint64_t fingerprint = 0;
    size_t min_bytes = 0;  // smallest encoding (strings empty, variable arrays empty)
    std::vector<Member> members;
  };
  static constexpr int kMaxSlots = 16;

 private:
  std::vector<Compiled> compiled_;
  std::map<std::string, LcmStruct> structs_;     // by full name
  std::map<uint64_t, std::string> by_fingerprint_;
  std::map<std::string, uint64_t> fingerprints_;
};

// The schemas of msgs/*.lcm, embedded at build time.
const LcmSchema& tunesim_schema();

}  // namespace tunesim::msgs
