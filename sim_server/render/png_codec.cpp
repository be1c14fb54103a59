#include "sim_server/render/png_codec.hpp"

#include <png.h>
#include <zlib.h>

#include <cstdlib>
#include <cstring>

namespace tunesim {

namespace {

struct WriteSink {
  std::vector<uint8_t>* out;
};
void write_bytes(png_structp png, png_bytep data, png_size_t length) {
  auto* sink = static_cast<WriteSink*>(png_get_io_ptr(png));
  sink->out->insert(sink->out->end(), data, data + length);
}
void flush_nothing(png_structp) {}

struct ReadSource {
  const uint8_t* data;
  size_t size;
  size_t offset;
};
void read_bytes(png_structp png, png_bytep data, png_size_t length) {
  auto* src = static_cast<ReadSource*>(png_get_io_ptr(png));
  if (src->offset + length > src->size) png_error(png, "PNG data truncated");
  std::memcpy(data, src->data + src->offset, length);
  src->offset += length;
}

struct ErrorText {
  char text[256] = {0};
};
void on_error(png_structp png, png_const_charp msg) {
  auto* e = static_cast<ErrorText*>(png_get_error_ptr(png));
  std::strncpy(e->text, msg, sizeof e->text - 1);
  png_longjmp(png, 1);
}
void on_warning(png_structp, png_const_charp) {}

// libpng's and zlib's working memory for one encode (zlib's deflate state alone is ~260 KB at
// level 1, in five blocks of up to 64 KB, allocated and freed for every frame) comes from a
// block per thread that every encode on that thread reuses: no allocation, no page faults and
// no trimming of the heap per frame. Its pages are touched once, when it is created (vector's
// zero fill). Anything that does not fit goes to malloc.
struct EncodeArena {
  static constexpr size_t kBytes = 512 * 1024;
  std::vector<uint8_t> block = std::vector<uint8_t>(kBytes);
  size_t used = 0;
  bool owns(const void* p) const { return p >= block.data() && p < block.data() + block.size(); }
};
png_voidp arena_malloc(png_structp png, png_alloc_size_t n) {
  auto* a = static_cast<EncodeArena*>(png_get_mem_ptr(png));
  const size_t need = (static_cast<size_t>(n) + 15) & ~size_t{15};  // malloc's 16-byte alignment
  if (a && need <= a->block.size() - a->used) {
    void* p = a->block.data() + a->used;
    a->used += need;
    return p;
  }
  return std::malloc(n);
}
void arena_free(png_structp png, png_voidp p) {
  auto* a = static_cast<EncodeArena*>(png_get_mem_ptr(png));
  if (a && a->owns(p)) return;  // the whole block is reused by the next encode
  std::free(p);
}

int filter_flags(PngFilter f) {
  switch (f) {
    case PngFilter::None: return PNG_FILTER_NONE;
    case PngFilter::Sub: return PNG_FILTER_SUB;
    case PngFilter::Up: return PNG_FILTER_UP;
    case PngFilter::Paeth: return PNG_FILTER_PAETH;
    case PngFilter::All: return PNG_ALL_FILTERS;
  }
  return PNG_FILTER_SUB;
}

}  // namespace

Result<std::vector<uint8_t>> encode_png(const uint8_t* rgba, int width, int height, const PngEncodeOptions& options) {
  std::vector<uint8_t> out;
  ErrorText err;
  thread_local EncodeArena arena;
  arena.used = 0;  // the previous encode on this thread has destroyed its png struct
  png_structp png =
      png_create_write_struct_2(PNG_LIBPNG_VER_STRING, &err, on_error, on_warning, &arena, arena_malloc, arena_free);
  if (!png) return error("png_create_write_struct failed");
  png_infop info = png_create_info_struct(png);
  // Everything the longjmp may skip over lives outside this frame or is trivially destructible.
  std::vector<png_bytep> rows(static_cast<size_t>(height));
  thread_local std::vector<uint8_t> rgb;  // reused by each thread's next frame
  WriteSink sink{&out};
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return error(std::string("PNG encoding failed: ") + err.text);
  }
  out.reserve(static_cast<size_t>(width) * height);
  png_set_write_fn(png, &sink, write_bytes, flush_nothing);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8,
               options.keep_alpha ? PNG_COLOR_TYPE_RGBA : PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, options.compression_level);
  if (options.run_length) png_set_compression_strategy(png, Z_RLE);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, filter_flags(options.filter));
  png_write_info(png, info);
  if (options.keep_alpha) {
    for (int y = 0; y < height; ++y)
      rows[y] = const_cast<png_bytep>(rgba + static_cast<size_t>(y) * width * 4);
  } else {
    rgb.resize(static_cast<size_t>(width) * height * 3);
    const size_t n = static_cast<size_t>(width) * height;
    for (size_t i = 0; i < n; ++i) {
      rgb[3 * i] = rgba[4 * i];
      rgb[3 * i + 1] = rgba[4 * i + 1];
      rgb[3 * i + 2] = rgba[4 * i + 2];
    }
    for (int y = 0; y < height; ++y) rows[y] = rgb.data() + static_cast<size_t>(y) * width * 3;
  }
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return out;
}

Result<DecodedImage> decode_png(const uint8_t* bytes, size_t size) {
  DecodedImage img;
  if (size < 8 || png_sig_cmp(bytes, 0, 8) != 0) return error("not a PNG file (bad signature)");
  ErrorText err;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &err, on_error, on_warning);
  if (!png) return error("png_create_read_struct failed");
  png_infop info = png_create_info_struct(png);
  ReadSource src{bytes, size, 0};
  std::vector<png_bytep> rows;
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    img.rgba.clear();
    return error(std::string("PNG decoding failed: ") + err.text);
  }
  png_set_read_fn(png, &src, read_bytes);
  png_read_info(png, info);
  const png_uint_32 w = png_get_image_width(png, info), h = png_get_image_height(png, info);
  const int color = png_get_color_type(png, info), depth = png_get_bit_depth(png, info);
  if (depth == 16) png_set_strip_16(png);
  if (color == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (color == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
  if (color == PNG_COLOR_TYPE_GRAY || color == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_gray_to_rgb(png);
  if (!(color & PNG_COLOR_MASK_ALPHA) && !png_get_valid(png, info, PNG_INFO_tRNS))
    png_set_filler(png, 0xff, PNG_FILLER_AFTER);
  png_read_update_info(png, info);
  if (w == 0 || h == 0 || w > 16384 || h > 16384 || png_get_rowbytes(png, info) != w * 4) {
    png_destroy_read_struct(&png, &info, nullptr);
    return Error{"unsupported PNG size or layout", "size", std::to_string(w) + "x" + std::to_string(h),
                 "[1, 16384]x[1, 16384], 8-bit"};
  }
  img.rgba.resize(static_cast<size_t>(w) * h * 4);
  rows.resize(h);
  for (png_uint_32 y = 0; y < h; ++y) rows[y] = img.rgba.data() + static_cast<size_t>(y) * w * 4;
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  img.width = static_cast<int>(w);
  img.height = static_cast<int>(h);
  return img;
}

}  // namespace tunesim
