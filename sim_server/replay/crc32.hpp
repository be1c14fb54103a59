#pragma once
// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320, init and final xor 0xFFFFFFFF), the
// checksum of zlib / PNG: crc32("123456789") = 0xCBF43926. Slicing-by-8, ~1 byte per cycle.
#include <cstddef>
#include <cstdint>
#include <span>

namespace tunesim {

// Continues a running CRC: crc32_update(crc32_update(0, a), b) == crc32(a ++ b).
uint32_t crc32_update(uint32_t crc, const uint8_t* data, size_t size);
inline uint32_t crc32(std::span<const uint8_t> bytes) { return crc32_update(0, bytes.data(), bytes.size()); }

}  // namespace tunesim
