#pragma once
// Plain-data reflection: for_each_field(obj, visitor) calls visitor(name, value&) for every
// field of a state or parameter struct, in a fixed order. Snapshot processors use it to save,
// load, diff by named field and hash without knowing the struct; padding never reaches bytes.
// Field value types are limited to: double, float, bool, int32_t, uint32_t, uint64_t, uint8_t.
#include <cstdint>
#include <string>

#include "sim_server/core/math.hpp"

namespace tunesim {

// Expands a Vec3 / Quat into named scalar fields ("name.x", ...).
template <class V>
void visit_vec3(const std::string& name, Vec3& v, V&& visit) {
  visit(name + ".x", v.x());
  visit(name + ".y", v.y());
  visit(name + ".z", v.z());
}
template <class V>
void visit_quat(const std::string& name, Quat& q, V&& visit) {
  visit(name + ".w", q.w());
  visit(name + ".x", q.x());
  visit(name + ".y", q.y());
  visit(name + ".z", q.z());
}

}  // namespace tunesim
