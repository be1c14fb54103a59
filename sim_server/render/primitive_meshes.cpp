#include "sim_server/render/primitive_meshes.hpp"

#include <cmath>

#include "sim_server/core/math.hpp"

namespace tunesim {

namespace {
void push(PrimitiveMesh& m, double x, double y, double z, double nx, double ny, double nz) {
  for (double f : {x, y, z, nx, ny, nz}) m.vertices.push_back(static_cast<float>(f));
}
uint32_t vertex_count(const PrimitiveMesh& m) { return static_cast<uint32_t>(m.vertices.size() / 6); }
}  // namespace

PrimitiveMesh make_unit_box() {
  PrimitiveMesh m;
  for (int axis = 0; axis < 3; ++axis)
    for (int sign = -1; sign <= 1; sign += 2) {
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      const uint32_t base = vertex_count(m);
      for (int k = 0; k < 4; ++k) {
        double p[3], n[3] = {0, 0, 0};
        p[axis] = sign;
        p[a] = (k == 1 || k == 2) ? 1 : -1;
        p[b] = (k >= 2) ? 1 : -1;
        n[axis] = sign;
        push(m, p[0], p[1], p[2], n[0], n[1], n[2]);
      }
      if (sign > 0)  // counter-clockwise seen from outside
        m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
      else
        m.indices.insert(m.indices.end(), {base, base + 2, base + 1, base, base + 3, base + 2});
    }
  return m;
}

PrimitiveMesh make_unit_cylinder(int segments) {
  PrimitiveMesh m;
  for (int i = 0; i <= segments; ++i) {  // side
    const double t = 2 * kPi * i / segments, c = std::cos(t), s = std::sin(t);
    push(m, c, -0.5, s, c, 0, s);
    push(m, c, 0.5, s, c, 0, s);
  }
  for (int i = 0; i < segments; ++i) {
    const uint32_t a = static_cast<uint32_t>(2 * i);
    m.indices.insert(m.indices.end(), {a, a + 1, a + 2, a + 1, a + 3, a + 2});
  }
  for (int cap = -1; cap <= 1; cap += 2) {
    const uint32_t centre = vertex_count(m);
    push(m, 0, 0.5 * cap, 0, 0, cap, 0);
    for (int i = 0; i <= segments; ++i) {
      const double t = 2 * kPi * i / segments;
      push(m, std::cos(t), 0.5 * cap, std::sin(t), 0, cap, 0);
    }
    for (int i = 0; i < segments; ++i)
      m.indices.insert(m.indices.end(), {centre, centre + 1 + i, centre + 2 + i});
  }
  return m;
}

PrimitiveMesh make_unit_sphere(int rings, int segments) {
  PrimitiveMesh m;
  for (int r = 0; r <= rings; ++r) {
    const double phi = kPi * r / rings;
    for (int s = 0; s <= segments; ++s) {
      const double t = 2 * kPi * s / segments;
      const double x = std::sin(phi) * std::cos(t), y = std::sin(phi) * std::sin(t), z = std::cos(phi);
      push(m, x, y, z, x, y, z);
    }
  }
  const uint32_t row = static_cast<uint32_t>(segments + 1);
  for (uint32_t r = 0; r < static_cast<uint32_t>(rings); ++r)
    for (uint32_t s = 0; s < static_cast<uint32_t>(segments); ++s) {
      const uint32_t a = r * row + s, b = a + row;
      m.indices.insert(m.indices.end(), {a, b, a + 1, a + 1, b, b + 1});
    }
  return m;
}

}  // namespace tunesim
