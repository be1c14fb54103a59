#pragma once
// Layout of the typed DDS samples: one table entry per msgs/*.lcm struct, GENERATED at build time
// by msgs/lcm_to_idl.cpp together with the IDL that idlc compiles (so field order, kinds and
// the C offsets idlc chose come from the same schema text and cannot drift). The generic codec
// (dds_sample_codec.hpp) walks these tables to turn LCM bytes into a sample and back.
//
// Mapping, per LCM member (in .lcm order):
//   int8_t -> octet (the same bits; see lcm_to_idl.cpp), int16_t -> short, int32_t -> long,
//   int64_t -> long long, float, double, boolean, byte -> octet, string, struct -> the struct;
//   fixed dimensions T x[3][4] -> IDL array (inline in the C struct, row-major);
//   one variable dimension T x[n] -> sequence<T> (dds_sequence_t in C); the size member n
//   stays a field of its own, so a sample carries exactly what the LCM encoding carries.
#include <cstddef>
#include <cstdint>
#include <string_view>

struct dds_topic_descriptor;

namespace tunesim::transport {

enum class DdsKind : uint8_t { I8, I16, I32, I64, F32, F64, STR, BOOL, BYTE, STRUCT };

struct DdsMember {
  const char* name;
  DdsKind kind;
  uint32_t offset;       // offsetof in the idlc-generated C struct
  uint32_t fixed_count;  // elements inline (product of fixed dimensions; 1 for a scalar)
  bool sequence;         // one variable dimension: a dds_sequence_t at offset
  int32_t sub;           // STRUCT: index into dds_types()
  int32_t size_member;   // sequence: index (in this struct) of the integer member that sizes it
};

struct DdsType {
  const char* lcm_name;   // "tunesim.state_t"
  const char* dds_name;   // "tunesim::state_t"
  const char* channel;    // last channel name component ("STATE"), "" for embedded-only types
  const dds_topic_descriptor* descriptor;
  uint32_t sample_size;   // sizeof the C struct
  uint64_t fingerprint;   // LCM fingerprint (first 8 bytes of a top-level encoding)
  const DdsMember* members;
  uint32_t member_count;
};

struct DdsTypeTable {
  const DdsType* types;
  size_t count;
};

// The generated table of msgs/*.lcm (nested types before the types that embed them).
DdsTypeTable dds_types();

// The type of a channel by its last name component (TUNESIM/<instance>/STATE -> state_t), or
// nullptr when the schema has no type for it. The mapping is each .lcm file's
// "TUNESIM/<instance>/NAME" header comment.
const DdsType* dds_type_for_channel(std::string_view channel);

}  // namespace tunesim::transport
