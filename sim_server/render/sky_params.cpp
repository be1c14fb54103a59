#include "sim_server/render/sky_params.hpp"

#include <cmath>
#include <sstream>

namespace tunesim {

Vec3 sun_direction(const SkyParams& p) {
  const double c = std::cos(p.sun_elevation_rad);
  return Vec3(c * std::cos(p.sun_azimuth_rad), c * std::sin(p.sun_azimuth_rad), std::sin(p.sun_elevation_rad));
}

namespace {
Error range_error(const char* field, double value, const char* range) {
  std::ostringstream v;
  v << value;
  return Error{std::string(field) + " = " + v.str() + " is out of range " + range, field, v.str(), range};
}
}  // namespace

Result<void> validate_sky_params(const SkyParams& p) {
  if (!std::isfinite(p.sun_azimuth_rad)) return range_error("sky.sun_azimuth_rad", p.sun_azimuth_rad, "(finite)");
  if (!(p.sun_elevation_rad >= -0.5 && p.sun_elevation_rad <= 1.5))
    return range_error("sky.sun_elevation_rad", p.sun_elevation_rad, "[-0.5, 1.5]");
  if (!(p.sun_angular_radius_rad > 0 && p.sun_angular_radius_rad <= 0.5))
    return range_error("sky.sun_angular_radius_rad", p.sun_angular_radius_rad, "(0, 0.5]");
  if (!(p.star_density >= 0 && p.star_density <= 1)) return range_error("sky.star_density", p.star_density, "[0, 1]");
  if (!(p.cloud_cover >= 0 && p.cloud_cover <= 1)) return range_error("sky.cloud_cover", p.cloud_cover, "[0, 1]");
  if (p.face_px < 16 || p.face_px > 2048) return range_error("sky.face_px", p.face_px, "[16, 2048]");
  return {};
}

}  // namespace tunesim
