#pragma once
// A component's field table, built once from its for_each_field: name, byte offset inside the
// component object and scalar type of every field. Saving / loading through the table writes
// each field little-endian in for_each_field order, so struct padding never reaches an image.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "sim_server/util/result.hpp"

namespace tunesim {

enum class FieldType : uint8_t { F64, F32, Bool, I32, U32, U64, U8 };
size_t field_type_size(FieldType t);

struct FieldEntry {
  std::string name;
  size_t object_offset = 0;  // byte offset of the value inside the component object
  size_t image_offset = 0;   // byte offset of the value inside a saved image
  FieldType type = FieldType::F64;
};

class FieldLayout {
 public:
  // visit_all(object, visitor) must call visitor(name, value&) for every field of object.
  template <class T, class VisitAll>
  static FieldLayout build(VisitAll&& visit_all) {
    FieldLayout layout;
    T probe{};
    const auto* base = reinterpret_cast<const unsigned char*>(&probe);
    visit_all(probe, [&](const std::string& name, auto& value) {
      using V = std::remove_cvref_t<decltype(value)>;
      const auto* at = reinterpret_cast<const unsigned char*>(&value);
      layout.add(name, static_cast<size_t>(at - base), type_of<V>(), sizeof(T));
    });
    layout.build_runs();
    return layout;
  }

  const std::vector<FieldEntry>& fields() const { return fields_; }
  const std::vector<std::string>& names() const { return names_; }
  size_t image_size() const { return image_size_; }
  int find(std::string_view name) const;

  // Appends image_size() bytes read from the object at obj.
  void save(const void* obj, std::vector<uint8_t>& out) const;
  // Writes image_size() bytes to dst.
  void save_to(const void* obj, uint8_t* dst) const;
  // Ok, or an Error naming the field (and its offset), value and allowed values of the first
  // invalid value: bool byte not 0/1, non-finite number; a wrong size is field "image_bytes".
  Result<void> check(std::span<const uint8_t> image) const;
  void load(std::span<const uint8_t> image, void* obj) const;  // image already check()ed
  // Exact text of a field's value in an image (%.17g for floating point).
  std::string format(std::span<const uint8_t> image, const FieldEntry& f) const;
  bool same(std::span<const uint8_t> a, std::span<const uint8_t> b, const FieldEntry& f) const;
  void perturb(void* obj, const FieldEntry& f) const;

 private:
  template <class V>
  static constexpr FieldType type_of() {
    if constexpr (std::is_same_v<V, double>) return FieldType::F64;
    else if constexpr (std::is_same_v<V, float>) return FieldType::F32;
    else if constexpr (std::is_same_v<V, bool>) return FieldType::Bool;
    else if constexpr (std::is_same_v<V, int32_t>) return FieldType::I32;
    else if constexpr (std::is_same_v<V, uint32_t>) return FieldType::U32;
    else if constexpr (std::is_same_v<V, uint64_t>) return FieldType::U64;
    else if constexpr (std::is_same_v<V, uint8_t>) return FieldType::U8;
    else static_assert(sizeof(V) == 0, "field type not supported by snapshots");
  }
  void add(const std::string& name, size_t object_offset, FieldType type, size_t object_size);
  void build_runs();

  // Consecutive non-bool fields adjacent both in the object and in the image: one memcpy each.
  struct Run {
    uint32_t object_offset, image_offset, size;
    bool is_bool;
  };
  std::vector<Run> runs_;

  std::vector<FieldEntry> fields_;
  std::vector<std::string> names_;
  size_t image_size_ = 0;
};

}  // namespace tunesim
