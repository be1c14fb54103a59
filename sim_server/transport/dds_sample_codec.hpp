#pragma once
// LCM bytes <-> typed DDS sample, for any type of the generated table (dds_types.hpp), by one
// walk over the table: no per-type code. The LCM encoding is canonical (big-endian fields in
// schema order, strings as length + chars + NUL, nested structs without a fingerprint), so
// bytes -> sample -> bytes gives the same bytes and the authentication tag over them still
// verifies at the receiver.
#include <cstdint>
#include <string>
#include <vector>

#include "sim_server/transport/dds_types.hpp"
#include "sim_server/util/result.hpp"

namespace tunesim::transport {

// Fills *sample (zeroed memory of type.sample_size bytes, from dds_alloc) from a well-formed
// encoding of type: the bytes are first checked against the schema (msgs/lcm_schema.hpp);
// booleans must be 0 or 1 (any other byte would not survive the trip). On an error the sample
// may hold partial data: release it with dds_free_sample_contents either way.
Result<void> dds_sample_from_lcm(const DdsType& type, const uint8_t* data, size_t size, void* sample);

// Releases what dds_sample_from_lcm allocated inside *sample (not the sample itself).
void dds_free_sample_contents(const DdsType& type, void* sample);

// Encodes a sample as LCM bytes (fingerprint first) into *out, exactly as it stands: array
// size members keep their value and sequences their length, so a sample whose size member
// disagrees with its sequence gives bytes that the receiver's checked decoder rejects as
// malformed (it never reads outside a sequence's _length elements). A null string is encoded
// as the empty string.
void dds_sample_to_lcm(const DdsType& type, const void* sample, std::vector<uint8_t>* out);

}  // namespace tunesim::transport
