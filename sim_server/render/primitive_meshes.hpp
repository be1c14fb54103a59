#pragma once
// Unit meshes for debug solids: box [-1, 1]^3, cylinder of radius 1 along y in [-0.5, 0.5],
// sphere of radius 1. Vertices are (position, normal) triples of floats.
#include <cstdint>
#include <vector>

namespace tunesim {

struct PrimitiveMesh {
  std::vector<float> vertices;    // x y z nx ny nz per vertex
  std::vector<uint32_t> indices;  // triangles
};

PrimitiveMesh make_unit_box();
PrimitiveMesh make_unit_cylinder(int segments = 24);
PrimitiveMesh make_unit_sphere(int rings = 8, int segments = 12);

}  // namespace tunesim
