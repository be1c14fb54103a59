#include "sim_server/replay/field_layout.hpp"

#include <bit>
#include <cassert>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

namespace tunesim {

namespace {
template <class T>
T read_as(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
}  // namespace

static_assert(std::endian::native == std::endian::little, "images are little-endian; port the byte order");

size_t field_type_size(FieldType t) {
  switch (t) {
    case FieldType::F64: return 8;
    case FieldType::F32: return 4;
    case FieldType::Bool: return 1;
    case FieldType::I32: return 4;
    case FieldType::U32: return 4;
    case FieldType::U64: return 8;
    case FieldType::U8: return 1;
  }
  return 0;
}

void FieldLayout::add(const std::string& name, size_t object_offset, FieldType type, size_t object_size) {
  const size_t size = field_type_size(type);
  assert(object_offset + size <= object_size && "field outside its component object");
  (void)object_size;
  fields_.push_back(FieldEntry{name, object_offset, image_size_, type});
  names_.push_back(name);
  image_size_ += size;
}

int FieldLayout::find(std::string_view name) const {
  for (size_t i = 0; i < fields_.size(); ++i)
    if (fields_[i].name == name) return static_cast<int>(i);
  return -1;
}

void FieldLayout::build_runs() {
  runs_.clear();
  for (const auto& f : fields_) {
    const uint32_t size = static_cast<uint32_t>(field_type_size(f.type));
    const bool is_bool = f.type == FieldType::Bool;
    if (!is_bool && !runs_.empty() && !runs_.back().is_bool &&
        runs_.back().object_offset + runs_.back().size == f.object_offset &&
        runs_.back().image_offset + runs_.back().size == f.image_offset) {
      runs_.back().size += size;
      continue;
    }
    runs_.push_back(Run{static_cast<uint32_t>(f.object_offset), static_cast<uint32_t>(f.image_offset), size, is_bool});
  }
}

void FieldLayout::save(const void* obj, std::vector<uint8_t>& out) const {
  const size_t start = out.size();
  out.resize(start + image_size_);
  save_to(obj, out.data() + start);
}

void FieldLayout::save_to(const void* obj, uint8_t* dst) const {
  const auto* src = static_cast<const unsigned char*>(obj);
  for (const Run& r : runs_) {
    if (r.is_bool) {
      bool b;
      std::memcpy(&b, src + r.object_offset, 1);
      dst[r.image_offset] = b ? 1 : 0;
    } else {
      std::memcpy(dst + r.image_offset, src + r.object_offset, r.size);
    }
  }
}

Result<void> FieldLayout::check(std::span<const uint8_t> image) const {
  if (image.size() != image_size_)
    return Error{"image is " + std::to_string(image.size()) + " bytes, expected " + std::to_string(image_size_),
                 "image_bytes", std::to_string(image.size()), std::to_string(image_size_)};
  for (const auto& f : fields_) {
    if (f.type == FieldType::Bool && image[f.image_offset] > 1)
      return Error{"field " + f.name + " at image offset " + std::to_string(f.image_offset) + ": bool byte is " +
                       std::to_string(image[f.image_offset]) + ", allowed 0 or 1",
                   f.name, std::to_string(image[f.image_offset]), "0 or 1"};
    // The sim never keeps a non-finite value (a non-finite car is reset within its tick, tunings
    // are validated), so one in an image is a damaged or crafted file.
    const uint8_t* p = image.data() + f.image_offset;
    const bool finite = f.type == FieldType::F64   ? std::isfinite(read_as<double>(p))
                        : f.type == FieldType::F32 ? std::isfinite(read_as<float>(p))
                                                   : true;
    if (!finite)
      return Error{"field " + f.name + " at image offset " + std::to_string(f.image_offset) + " = " + format(image, f) +
                       ", allowed: a finite number",
                   f.name, format(image, f), "a finite number"};
  }
  return {};
}

void FieldLayout::load(std::span<const uint8_t> image, void* obj) const {
  auto* dst = static_cast<unsigned char*>(obj);
  for (const Run& r : runs_) {
    if (r.is_bool) {
      const bool b = image[r.image_offset] != 0;
      std::memcpy(dst + r.object_offset, &b, 1);
    } else {
      std::memcpy(dst + r.object_offset, image.data() + r.image_offset, r.size);
    }
  }
}

std::string FieldLayout::format(std::span<const uint8_t> image, const FieldEntry& f) const {
  const uint8_t* p = image.data() + f.image_offset;
  char buf[64];
  switch (f.type) {
    case FieldType::F64: std::snprintf(buf, sizeof buf, "%.17g", read_as<double>(p)); break;
    case FieldType::F32: std::snprintf(buf, sizeof buf, "%.9g", double(read_as<float>(p))); break;
    case FieldType::Bool: return p[0] ? "true" : "false";
    case FieldType::I32: std::snprintf(buf, sizeof buf, "%" PRId32, read_as<int32_t>(p)); break;
    case FieldType::U32: std::snprintf(buf, sizeof buf, "%" PRIu32, read_as<uint32_t>(p)); break;
    case FieldType::U64: std::snprintf(buf, sizeof buf, "%" PRIu64, read_as<uint64_t>(p)); break;
    case FieldType::U8: std::snprintf(buf, sizeof buf, "%u", unsigned(p[0])); break;
  }
  return buf;
}

bool FieldLayout::same(std::span<const uint8_t> a, std::span<const uint8_t> b, const FieldEntry& f) const {
  return std::memcmp(a.data() + f.image_offset, b.data() + f.image_offset, field_type_size(f.type)) == 0;
}

void FieldLayout::perturb(void* obj, const FieldEntry& f) const {
  auto* p = static_cast<unsigned char*>(obj) + f.object_offset;
  switch (f.type) {
    case FieldType::F64: {
      double v = read_as<double>(p);
      v = v + std::fabs(v) * 1e-9 + 1e-12;
      std::memcpy(p, &v, 8);
      break;
    }
    case FieldType::F32: {
      float v = read_as<float>(p);
      v = v + std::fabs(v) * 1e-6f + 1e-9f;
      std::memcpy(p, &v, 4);
      break;
    }
    case FieldType::Bool: {
      bool b = read_as<bool>(p);
      b = !b;
      std::memcpy(p, &b, 1);
      break;
    }
    case FieldType::I32: { int32_t v = read_as<int32_t>(p) + 1; std::memcpy(p, &v, 4); break; }
    case FieldType::U32: { uint32_t v = read_as<uint32_t>(p) + 1; std::memcpy(p, &v, 4); break; }
    case FieldType::U64: { uint64_t v = read_as<uint64_t>(p) + 1; std::memcpy(p, &v, 8); break; }
    case FieldType::U8: { uint8_t v = uint8_t(p[0] + 1); p[0] = v; break; }
  }
}

}  // namespace tunesim
