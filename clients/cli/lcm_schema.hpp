#pragma once
// Run-time model of LCM type definitions (*.lcm text): parses the schemas, computes each type's
// fingerprint exactly as lcm-gen does, and decodes encoded messages into JSON by field name.
// Lets `tunesim spy` name and decode every channel without code generated per type.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace tunesim::cli {

struct LcmDimension {
  bool variable = false;  // true: size is the value of an earlier integer member
  std::string size;       // as written: "3" or a member name
};

struct LcmMember {
  std::string type;  // primitive name (int32_t, double, string, ...) or a struct's full name
  std::string name;
  std::vector<LcmDimension> dims;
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

  // Decodes a whole encoded message (fingerprint first). On failure returns nullopt and sets
  // error to what went wrong (unknown fingerprint, truncated at byte N, trailing bytes).
  // Byte arrays longer than max_bytes_shown are summarised as {"bytes": n}.
  std::optional<nlohmann::ordered_json> decode(const uint8_t* data, size_t size, std::string* type_name,
                                       std::string* error, size_t max_bytes_shown = 64) const;

 private:
  uint64_t compute_hash(const std::string& full_name, std::vector<std::string>& parents) const;
  std::map<std::string, LcmStruct> structs_;     // by full name
  std::map<uint64_t, std::string> by_fingerprint_;
  std::map<std::string, uint64_t> fingerprints_;
};

// The schemas of msgs/*.lcm, embedded at build time.
const LcmSchema& tunesim_schema();

}  // namespace tunesim::cli
