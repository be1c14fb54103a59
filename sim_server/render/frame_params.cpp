#include <cmath>
#include <sstream>

#include "sim_server/render/frame_service.hpp"

namespace tunesim {

std::string validate_frame_params(const FrameParams& p) {
  std::ostringstream s;
  if (p.width < 16 || p.width > kMaxFrameWidth) {
    s << "width = " << p.width << " is out of range [16, " << kMaxFrameWidth << "]";
  } else if (p.height < 16 || p.height > kMaxFrameHeight) {
    s << "height = " << p.height << " is out of range [16, " << kMaxFrameHeight << "]";
  } else if (static_cast<int>(p.camera) > static_cast<int>(CameraKind::Free)) {
    s << "camera = " << static_cast<int>(p.camera) << " is out of range [0, 3] (0 chase, 1 orbit, 2 top_down, 3 free)";
  } else if (static_cast<int>(p.format) > static_cast<int>(FrameFormat::RawRgba)) {
    s << "format = " << static_cast<int>(p.format) << " is out of range [0, 1] (0 png, 1 raw_rgba)";
  } else if (!std::isfinite(p.orbit_angle_rad)) {
    s << "orbit_angle_rad = " << p.orbit_angle_rad << " is out of range (finite)";
  } else if (!std::isfinite(p.camera_distance_m) ||
             (p.camera_distance_m != 0 && (p.camera_distance_m < 1 || p.camera_distance_m > 500))) {
    s << "camera_distance_m = " << p.camera_distance_m << " is out of range (0 = default, or [1, 500] m)";
  } else if (!std::isfinite(p.camera_height_m) ||
             (p.camera_height_m != 0 && (p.camera_height_m < 0.1 || p.camera_height_m > 200))) {
    s << "camera_height_m = " << p.camera_height_m << " is out of range (0 = default, or [0.1, 200] m)";
  } else if (p.camera == CameraKind::Free) {
    if (!p.eye_m.allFinite() || p.eye_m.cwiseAbs().maxCoeff() > 1e6) {
      s << "eye_m = (" << p.eye_m.x() << ", " << p.eye_m.y() << ", " << p.eye_m.z()
        << ") is out of range (finite, |coordinate| <= 1e6 m)";
    } else if (!p.target_m.allFinite() || p.target_m.cwiseAbs().maxCoeff() > 1e6) {
      s << "target_m = (" << p.target_m.x() << ", " << p.target_m.y() << ", " << p.target_m.z()
        << ") is out of range (finite, |coordinate| <= 1e6 m)";
    } else if ((p.target_m - p.eye_m).norm() < 1e-3) {
      s << "target_m is " << (p.target_m - p.eye_m).norm() << " m from eye_m; it must be at least 0.001 m away";
    }
  }
  return s.str();
}

}  // namespace tunesim
