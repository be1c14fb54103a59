#pragma once
// The static part of the scene as plain CPU data: the track surface mesh sampled from
// Track::surface(u, v), the ground under a loop, and the blockers. Built once per track.
#include <cstdint>
#include <memory>
#include <vector>

#include "sim_server/core/math.hpp"
#include "sim_server/physics/track.hpp"

namespace tunesim {

struct SurfaceVertex {
  float position[3];  // world, m
  float normal[3];    // unit
  float uv[2];        // track coordinates (u along the centreline, v lateral), m
  float bump_m;       // height of the bumps above the unbumped surface here, m (0 off bumps)
};

struct SurfaceMesh {
  std::vector<SurfaceVertex> vertices;
  std::vector<uint32_t> indices;  // triangles
};

struct SceneGeometry {
  bool flat_plane = true;      // the surface is the infinite plane z = 0 (no ground drawn)
  double half_width_m = 6.0;   // drivable half width; kerbs (1 m) then shoulders beyond it
  SurfaceMesh surface;         // track (or plane) mesh
  SurfaceMesh ground;          // around a loop: embankment ramps, then flat ground at ground_z_m
                               // (empty for planes)
  std::vector<Bollard> bollards;
  std::vector<WallPiece> walls;
  Vec3 centre_m{0, 0, 0};      // centre of the track's bounding box
  double radius_m = 50;        // half diagonal of that box
  std::shared_ptr<const Track> track;  // the cameras keep their eyes above its surface
};

// Sampling along u is adaptive: at most u_step_m, at most max_turn_rad of heading per step in
// arcs, and bump_samples per bump length over bumps. Across, the surface is linear in v (the
// bank is a straight line and a bump spans the whole width), so few v samples are exact;
// vertex count dominates llvmpipe's frame time, so keep it low.
struct SceneGeometryOptions {
  double u_step_m = 2.0;         // largest sampling step along the loop, [0.05, 10]
  double max_turn_rad = 0.035;   // largest heading change per step in arcs (2 degrees)
  int bump_samples = 12;         // steps per bump length over bumps
  int v_samples = 5;             // lateral samples across the surface (>= 2)
  double kerb_width_m = 1.0;     // unused: the road mesh spans the track's shoulders
  double plane_half_size_m = 2000;  // flat plane / ground extent
};

SceneGeometry build_scene_geometry(const Track& track, const SceneGeometryOptions& options = {});

// A square of side 2 * half_size_m at height z_m, uv = world xy; used for planes and ground.
SurfaceMesh make_plane_mesh(double centre_x_m, double centre_y_m, double z_m, double half_size_m);

}  // namespace tunesim
