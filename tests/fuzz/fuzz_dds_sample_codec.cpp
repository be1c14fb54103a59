// libFuzzer harness: the DDS sample codec (sim_server/transport/dds_sample_codec.hpp) for every
// type of the generated table, both ways, as the DDS bus calls it. Input: one mode byte, then
//   mode < 0x80: LCM bytes. For each type, dds_sample_from_lcm; what it accepts must come back
//     from dds_sample_to_lcm as exactly the same bytes (the authentication tag is verified over
//     the re-encoded bytes, so any difference would reject a genuine message).
//   mode >= 0x80: 8 mutation bytes, then LCM bytes. A sample the codec accepted is then altered
//     the way a hostile DDS writer's sample can differ from any LCM message: every size member
//     of a sequence set from the mutation bytes (so it disagrees with the sequence's _length),
//     and the first string set to NULL. dds_sample_to_lcm must encode it without reading
//     outside the sample, and the bytes must be either rejected by dds_sample_from_lcm (the
//     receiver counts them as malformed) or accepted and round-trip exactly.
// Beyond these properties: no crash, no leak, no sanitizer report.
#include <dds/dds.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "sim_server/transport/dds_sample_codec.hpp"
#include "sim_server/transport/dds_types.hpp"

namespace {

using namespace tunesim::transport;

void set_integer(void* sample, const DdsMember& m, int64_t v) {
  uint8_t* p = static_cast<uint8_t*>(sample) + m.offset;
  switch (m.kind) {
    case DdsKind::I8: { const int8_t x = static_cast<int8_t>(v); std::memcpy(p, &x, 1); break; }
    case DdsKind::I16: { const int16_t x = static_cast<int16_t>(v); std::memcpy(p, &x, 2); break; }
    case DdsKind::I32: { const int32_t x = static_cast<int32_t>(v); std::memcpy(p, &x, 4); break; }
    case DdsKind::I64: std::memcpy(p, &v, 8); break;
    default: break;
  }
}

// Size members from the mutation bytes; the first top-level string freed and set to NULL.
void mutate(const DdsType& type, void* sample, const uint8_t* mut) {
  size_t k = 0;
  bool string_done = false;
  for (uint32_t i = 0; i < type.member_count; ++i) {
    const DdsMember& m = type.members[i];
    if (m.sequence) {
      const int8_t b = static_cast<int8_t>(mut[k++ % 8]);
      const int64_t v = b < -100 ? INT64_MIN : b > 100 ? INT64_MAX : b;  // small, negative, extreme
      set_integer(sample, type.members[m.size_member], v);
    } else if (m.kind == DdsKind::STR && !string_done && (mut[7] & 1)) {
      char* s;
      uint8_t* p = static_cast<uint8_t*>(sample) + m.offset;
      std::memcpy(&s, p, sizeof s);
      dds_free(s);
      s = nullptr;
      std::memcpy(p, &s, sizeof s);
      string_done = true;
    }
  }
}

void check_round_trip(const DdsType& type, const std::vector<uint8_t>& bytes) {
  void* again = dds_alloc(type.sample_size);
  std::vector<uint8_t> back;
  if (dds_sample_from_lcm(type, bytes.data(), bytes.size(), again)) {
    dds_sample_to_lcm(type, again, &back);
    if (back != bytes) std::abort();
  }
  dds_free_sample_contents(type, again);
  dds_free(again);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const bool mutating = data[0] >= 0x80;
  const size_t skip = mutating ? 9 : 1;
  if (size < skip) return 0;
  const uint8_t* lcm = data + skip;
  const size_t lcm_size = size - skip;
  const DdsTypeTable table = dds_types();
  for (size_t t = 0; t < table.count; ++t) {
    const DdsType& type = table.types[t];
    void* sample = dds_alloc(type.sample_size);  // zeroed, as the bus allocates it
    const tunesim::Result<void> filled = dds_sample_from_lcm(type, lcm, lcm_size, sample);
    if (filled) {
      std::vector<uint8_t> out;
      if (!mutating) {
        dds_sample_to_lcm(type, sample, &out);
        if (out.size() != lcm_size || std::memcmp(out.data(), lcm, lcm_size) != 0) std::abort();
      } else {
        mutate(type, sample, data + 1);
        dds_sample_to_lcm(type, sample, &out);
        check_round_trip(type, out);
      }
    } else if (filled.error().message.empty()) {
      std::abort();  // a refusal always says why (the bus logs and counts it)
    }
    dds_free_sample_contents(type, sample);
    dds_free(sample);
  }
  return 0;
}
