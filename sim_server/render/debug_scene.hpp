#pragma once
// The per-frame part of the scene as plain CPU data, built from a World: chassis box, wheels,
// suspension segments coloured by compression, a travel gauge beside each wheel, contact points
// and normals (drawn on top of everything), grip-loss and clamp markers, wheel trails, and the
// blockers. Pure function of its inputs (same world, same eye, same instances).
//
// Sizes are chosen to be read at 640x360: with a 60 degree vertical field of view a metre at
// distance d covers 360 / (2 d tan 30) = 312 / d pixels, so a shape of size s * max(1, d / 10)
// keeps at least 31 s pixels at any distance (the chase camera is ~9 m away, top-down 45 m).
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
  std::vector<LineVertex> normal_lines;                  // GL_LINES pairs, on top of everything
  std::vector<LineVertex> trail_lines;                   // GL_LINES pairs, thick
  std::vector<SolidInstance> overlay_spheres;            // contact points, on top of everything
};

// The debug palette (RGBA); the legend (hud.cpp) shows the same colours.
namespace debug_colors {
inline const Eigen::Vector4f kExtended(0.15f, 0.95f, 0.25f, 1), kHalf(1.0f, 0.9f, 0.1f, 1),
    kCompressed(1.0f, 0.15f, 0.1f, 1), kOutsideTravel(1.0f, 0.1f, 0.9f, 1);
inline const Eigen::Vector4f kGaugeRail(0.06f, 0.05f, 0.10f, 1), kGaugeTick(1, 1, 1, 1);
inline const Eigen::Vector4f kContact(1, 1, 1, 1), kContactSliding(1.0f, 0.45f, 0.05f, 1);
inline const Eigen::Vector4f kSlidingTyre(0.95f, 0.42f, 0.04f, 1);  // the whole tyre of a sliding wheel
inline const Eigen::Vector4f kClamp(1.0f, 0.1f, 0.1f, 1);           // a damper clamp has bound
inline const Eigen::Vector4f kTrail(0.2f, 0.9f, 1.0f, 1), kTrailAirborne(1.0f, 0.2f, 0.6f, 1);
inline const Eigen::Vector4f kNose(1.0f, 0.85f, 0.1f, 1);
}  // namespace debug_colors

// Gauge scale at this eye distance from the car: max(1, d / 10) (see above).
double debug_shape_scale(double eye_distance_m);

// Suspension colour from its length: green extended .. yellow .. red compressed inside
// [min_length_m, max_length_m]; magenta past either end (bump or droop stop).
Eigen::Vector4f suspension_color(double length_m, double min_length_m, double max_length_m);

// eye_m: the camera's eye; the gauges turn to face it and grow with its distance.
DebugScene build_debug_scene(const World& world, const SceneGeometry& geometry, const Vec3& eye_m);

}  // namespace tunesim
