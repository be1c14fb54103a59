#pragma once
// Compact per-tick record of what a tick consumed (FORMAT.md, "tick record"):
//   u8 flags   bit i (i < value field count): value i changed, followed by its new value;
//              bit 6: events follow; bit 7: a tuning follows
//   changed values (little-endian, field order of for_each_field(InputValues))
//   events:  u8 count, then count event codes
//   tuning:  the PhysicsParams image (for_each_field order)
// Values are compared bit for bit, so -0.0 vs 0.0 and NaN payloads are kept exactly.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "sim_server/physics/tick_inputs.hpp"
#include "sim_server/replay/field_layout.hpp"
#include "sim_server/util/result.hpp"

namespace tunesim {

class TickCodec {
 public:
  TickCodec();
  static const TickCodec& instance();

  size_t values_image_size() const { return values_.image_size(); }
  size_t max_record_size() const;
  void values_image(const InputValues& v, std::vector<uint8_t>& out) const;  // appends
  InputValues values_from_image(const uint8_t* image) const;

  // Appends the record of `in` given the values in force before it.
  void encode(const InputValues& previous, const TickInputs& in, std::vector<uint8_t>& out) const;
  // Decodes one record at data[0..size) into out (values start from `previous`). The record's
  // length, or an Error that names the byte offset within the record and why.
  Result<size_t> decode(const uint8_t* data, size_t size, const InputValues& previous, TickInputs& out) const;

 private:
  FieldLayout values_;
  FieldLayout tuning_;
};

}  // namespace tunesim
