#include <cmath>
#include <sstream>

#include "sim_server/render/frame_service.hpp"

namespace tunesim {

namespace {
// "field = value is out of range range", with the parts kept apart too.
template <typename V>
Error out_of_range(const std::string& field, const V& value, const std::string& range) {
  std::ostringstream v;
  v << value;
  return Error{field + " = " + v.str() + " is out of range " + range, field, v.str(), range};
}
std::string vec_text(const Eigen::Vector3d& p) {
  std::ostringstream s;
  s << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return s.str();
}
}  // namespace

Result<void> validate_frame_params(const FrameParams& p) {
  if (p.width < 16 || p.width > kMaxFrameWidth)
    return out_of_range("width", p.width, "[16, " + std::to_string(kMaxFrameWidth) + "]");
  if (p.height < 16 || p.height > kMaxFrameHeight)
    return out_of_range("height", p.height, "[16, " + std::to_string(kMaxFrameHeight) + "]");
  if (static_cast<int>(p.camera) > static_cast<int>(CameraKind::Free))
    return out_of_range("camera", static_cast<int>(p.camera), "[0, 3] (0 chase, 1 orbit, 2 top_down, 3 free)");
  if (static_cast<int>(p.format) > static_cast<int>(FrameFormat::RawRgba))
    return out_of_range("format", static_cast<int>(p.format), "[0, 1] (0 png, 1 raw_rgba)");
  if (!std::isfinite(p.orbit_angle_rad)) return out_of_range("orbit_angle_rad", p.orbit_angle_rad, "(finite)");
  if (!std::isfinite(p.camera_distance_m) ||
      (p.camera_distance_m != 0 && (p.camera_distance_m < 1 || p.camera_distance_m > 500)))
    return out_of_range("camera_distance_m", p.camera_distance_m, "(0 = default, or [1, 500] m)");
  if (!std::isfinite(p.camera_height_m) ||
      (p.camera_height_m != 0 && (p.camera_height_m < 0.1 || p.camera_height_m > 200)))
    return out_of_range("camera_height_m", p.camera_height_m, "(0 = default, or [0.1, 200] m)");
  if (p.camera == CameraKind::Free) {
    if (!p.eye_m.allFinite() || p.eye_m.cwiseAbs().maxCoeff() > 1e6)
      return out_of_range("eye_m", vec_text(p.eye_m), "(finite, |coordinate| <= 1e6 m)");
    if (!p.target_m.allFinite() || p.target_m.cwiseAbs().maxCoeff() > 1e6)
      return out_of_range("target_m", vec_text(p.target_m), "(finite, |coordinate| <= 1e6 m)");
    if (const double d = (p.target_m - p.eye_m).norm(); d < 1e-3) {
      std::ostringstream s;
      s << d;
      return Error{"target_m is " + s.str() + " m from eye_m; it must be at least 0.001 m away", "target_m",
                   s.str() + " m from eye_m", ">= 0.001 m from eye_m"};
    }
  }
  return {};
}

}  // namespace tunesim
