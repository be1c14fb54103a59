#pragma once
// PNG encoding of read-back frames and decoding (for tests, benches and clients), via libpng.
#include <cstdint>
#include <string>
#include <vector>

#include "sim_server/util/result.hpp"

namespace tunesim {

enum class PngFilter : uint8_t { None = 0, Sub = 1, Up = 2, Paeth = 4, All = 5 };

struct PngEncodeOptions {
  int compression_level = 1;  // zlib level [0, 9]; 1 is fast and still ~10x smaller than raw
  PngFilter filter = PngFilter::Sub;
  bool keep_alpha = false;     // false writes RGB (alpha is always 255 in frames)
  bool run_length = false;     // zlib Z_RLE strategy (measured slower than level 1 here)
};

// rgba: width * height * 4 bytes, rows top to bottom. Returns the PNG file bytes, or libpng's
// error.
Result<std::vector<uint8_t>> encode_png(const uint8_t* rgba, int width, int height, const PngEncodeOptions& options);

struct DecodedImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgba;  // width * height * 4, rows top to bottom
};

// Decodes any 8-bit PNG into RGBA; a clear error for truncated or non-PNG bytes.
Result<DecodedImage> decode_png(const uint8_t* bytes, size_t size);

}  // namespace tunesim
