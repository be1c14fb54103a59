#pragma once
// Camera placement for each CameraKind and the GL view / projection matrices.
//   Chase:   8 m behind the car along its heading, 3 m up, looking 4 m ahead of it.
//   Orbit:   10 m from the car at orbit_angle_rad counter-clockwise from its heading
//            (0 = in front, looking back at it; pi = behind), 4 m up.
//   TopDown: 45 m above the car, looking straight down, the car's heading up the image.
//   Free:    eye_m looking at target_m.
// camera_distance_m / camera_height_m replace the distances and heights above when non-zero.
// With a track, every eye is then lifted to at least kEyeClearanceM above the world's surface
// (road, embankment, ground), so no camera looks at the world from inside or below it; chase and
// orbit eyes also rise until their view of the car clears the surface.
#include <Eigen/Core>

#include "sim_server/core/world.hpp"
#include "sim_server/physics/track.hpp"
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
constexpr double kEyeClearanceM = 0.5;

// Lifts eye straight up until it is clearance_m above the height field under it, then along the
// closest point's normal until its distance to the surface is clearance_m (steep banks and
// embankments, where a vertical clearance alone leaves the surface nearer than that).
Vec3 eye_above_surface(const Track& track, const Vec3& eye_m, double clearance_m = kEyeClearanceM);

// Chase / orbit: lifts eye_m until the first three quarters of its sight line to target_m are
// clearance_m above the surface (an eye low on the outside of a bank would otherwise look at the
// car through the raised road edge). Loops only; planes have nothing to hide behind.
Vec3 eye_with_clear_view(const Track& track, const Vec3& eye_m, const Vec3& target_m, double clearance_m = 0.1);

CameraPose camera_pose(const FrameParams& params, const World& world, const Track* track = nullptr);

Eigen::Matrix4f look_at(const CameraPose& pose);
Eigen::Matrix4f perspective(double fov_y_rad, double aspect, double near_m, double far_m);

}  // namespace tunesim
