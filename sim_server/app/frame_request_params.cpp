#include "sim_server/app/frame_request_params.hpp"

namespace tunesim::app {

FrameParams frame_params_from(const tunesim::frame_request_t& r) {
  FrameParams params;
  params.width = r.width;
  params.height = r.height;
  params.camera = static_cast<CameraKind>(r.camera);
  params.format = static_cast<FrameFormat>(r.format);
  params.orbit_angle_rad = r.orbit_angle_rad;
  params.eye_m = Vec3(r.eye_m[0], r.eye_m[1], r.eye_m[2]);
  params.target_m = Vec3(r.target_m[0], r.target_m[1], r.target_m[2]);
  params.hud = r.hud;
  params.legend = r.legend;
  params.camera_distance_m = r.camera_distance_m;
  params.camera_height_m = r.camera_height_m;
  return params;
}

}  // namespace tunesim::app
