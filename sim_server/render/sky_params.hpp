#pragma once
// Parameters of the procedural synthwave sky; the cube map is re-rendered only when they change.
#include <cstdint>
#include <string>

#include "sim_server/core/math.hpp"
#include "sim_server/util/result.hpp"

namespace tunesim {

struct SkyParams {
  double sun_azimuth_rad = 0.6;     // counter-clockwise from world +x
  double sun_elevation_rad = 0.20;  // above the horizon, [-0.5, 1.5]
  double sun_angular_radius_rad = 0.14;  // (0, 0.5]
  double star_density = 1.0;        // [0, 1]
  double cloud_cover = 0.45;        // [0, 1]
  uint32_t seed = 1;                // shifts the star and cloud patterns
  int face_px = 512;                // cube map face size [16, 2048]
  bool operator==(const SkyParams&) const = default;
};

// Unit vector towards the centre of the sun.
Vec3 sun_direction(const SkyParams& p);
// The Error names the field, the value and the allowed range.
Result<void> validate_sky_params(const SkyParams& p);

}  // namespace tunesim
