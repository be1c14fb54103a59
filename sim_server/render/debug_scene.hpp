#pragma once
// The per-frame part of the scene as plain CPU data, built from a World: chassis box, wheels,
// suspension segments coloured by compression, contact points and normals, wheel trails, and
// the blockers. Pure function of its inputs (same world, same instances).
#include <vector>

#include <Eigen/Core>

#include "sim_server/core/world.hpp"
#include "sim_server/render/scene_geometry.hpp"

namespace tunesim {

// One instance of a unit primitive (see primitive_meshes.hpp); 21 floats, GPU layout.
struct SolidInstance {
  float model[16];   // column-major model matrix
  float color[4];    // RGBA, alpha < 1 is drawn blended after the opaque pass
  float stripes = 0; // dark sectors around the local y axis (wheels), 0 = none
};
static_assert(sizeof(SolidInstance) == 21 * sizeof(float));

struct LineVertex {
  float position[3];
  float color[4];
};
static_assert(sizeof(LineVertex) == 7 * sizeof(float));

struct DebugScene {
  std::vector<SolidInstance> boxes, cylinders, spheres;  // opaque
  std::vector<SolidInstance> translucent_boxes;          // chassis
  std::vector<LineVertex> normal_lines;                  // GL_LINES pairs, thin
  std::vector<LineVertex> trail_lines;                   // GL_LINES pairs, thick
};

// Suspension colour from its length: green extended .. yellow .. red compressed inside
// [min_length_m, max_length_m]; magenta past either end (bump or droop stop).
Eigen::Vector4f suspension_color(double length_m, double min_length_m, double max_length_m);

DebugScene build_debug_scene(const World& world, const SceneGeometry& geometry);

}  // namespace tunesim
