#pragma once
// Camera placement for each CameraKind and the GL view / projection matrices.
//   Chase:   8 m behind the car along its heading, 3 m up, looking 4 m ahead of it.
//   Orbit:   10 m from the car at orbit_angle_rad counter-clockwise from its heading
//            (0 = in front, looking back at it; pi = behind), 4 m up.
//   TopDown: 45 m above the car, looking straight down, the car's heading up the image.
//   Free:    eye_m looking at target_m.
#include <Eigen/Core>

#include "sim_server/core/world.hpp"
#include "sim_server/render/frame_service.hpp"

namespace tunesim {

struct CameraPose {
  Vec3 eye_m{0, 0, 10};
  Vec3 target_m{0, 0, 0};
  Vec3 up{0, 0, 1};
  double fov_y_rad = 1.0;  // vertical field of view
};

// Heading of the body x axis projected on the ground plane, rad.
double car_yaw_rad(const ChassisState& chassis);
CameraPose camera_pose(const FrameParams& params, const World& world);

Eigen::Matrix4f look_at(const CameraPose& pose);
Eigen::Matrix4f perspective(double fov_y_rad, double aspect, double near_m, double far_m);

}  // namespace tunesim
