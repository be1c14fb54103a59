#include "sim_server/render/camera.hpp"

#include <cmath>

namespace tunesim {

double car_yaw_rad(const ChassisState& chassis) {
  const Vec3 fwd = chassis.orientation * Vec3::UnitX();
  if (std::hypot(fwd.x(), fwd.y()) < 1e-9) return 0;
  return std::atan2(fwd.y(), fwd.x());
}

Vec3 eye_above_surface(const Track& track, const Vec3& eye_m, double clearance_m) {
  Vec3 e = eye_m;
  if (track.is_loop()) e.z() = std::max(e.z(), track.height_m(e.x(), e.y()) + clearance_m);
  for (int i = 0; i < 3; ++i) {
    const ClosestPoint c = track.project(e);
    if (!std::isfinite(c.signed_distance_m) || c.signed_distance_m >= clearance_m - 1e-9) break;
    // The world is a height field: its up side is the normal with z > 0.
    e = c.point_m + clearance_m * (c.normal.z() < 0 ? Vec3(-c.normal) : c.normal);
  }
  return e;
}

Vec3 eye_with_clear_view(const Track& track, const Vec3& eye_m, const Vec3& target_m, double clearance_m) {
  if (!track.is_loop()) return eye_m;
  // Raising the eye by d raises the point at fraction t of the way to the target by (1 - t) d,
  // so each sample needs d >= deficit / (1 - t). The last quarter is skipped: there the sight
  // line meets the car, and 1 / (1 - t) would magnify any small dip of the road next to it.
  double lift = 0;
  const Vec3 d = target_m - eye_m;
  for (int i = 1; i <= 24; ++i) {
    const double t = 0.75 * i / 24.0;
    const Vec3 p = eye_m + t * d;
    const double deficit = track.height_m(p.x(), p.y()) + clearance_m - p.z();
    if (deficit > 0) lift = std::max(lift, deficit / (1 - t));
  }
  return eye_m + Vec3(0, 0, lift);
}

CameraPose camera_pose(const FrameParams& params, const World& world, const Track* track) {
  const Vec3 car = world.car.chassis.position_m;
  const double yaw = car_yaw_rad(world.car.chassis);
  const Vec3 heading(std::cos(yaw), std::sin(yaw), 0);
  auto or_default = [](double v, double fallback) { return v != 0 ? v : fallback; };
  const double distance = params.camera_distance_m, height = params.camera_height_m;
  CameraPose pose;
  switch (params.camera) {
    case CameraKind::Chase:
      pose.eye_m = car - or_default(distance, 8.0) * heading + Vec3(0, 0, or_default(height, 3.0));
      pose.target_m = car + 4.0 * heading + Vec3(0, 0, 0.3);
      pose.fov_y_rad = 60.0 * kPi / 180.0;
      break;
    case CameraKind::Orbit: {
      const double a = yaw + params.orbit_angle_rad;
      pose.eye_m = car + or_default(distance, 10.0) * Vec3(std::cos(a), std::sin(a), 0) +
                   Vec3(0, 0, or_default(height, 4.0));
      pose.target_m = car;
      pose.fov_y_rad = 55.0 * kPi / 180.0;
      break;
    }
    case CameraKind::TopDown:
      pose.eye_m = car + Vec3(0, 0, or_default(distance, 45.0));
      pose.target_m = car;
      pose.up = heading;
      pose.fov_y_rad = 60.0 * kPi / 180.0;
      break;
    case CameraKind::Free:
      pose.eye_m = params.eye_m;
      pose.target_m = params.target_m;
      pose.fov_y_rad = 60.0 * kPi / 180.0;
      break;
  }
  if (track) {
    pose.eye_m = eye_above_surface(*track, pose.eye_m);
    if (params.camera == CameraKind::Chase || params.camera == CameraKind::Orbit)
      pose.eye_m = eye_with_clear_view(*track, pose.eye_m, pose.target_m);
  }
  if ((pose.target_m - pose.eye_m).norm() < 1e-3) pose.target_m = pose.eye_m + heading;  // lifted onto it
  // Looking (almost) straight up or down: any horizontal up vector will do.
  const Vec3 dir = (pose.target_m - pose.eye_m).normalized();
  if (std::abs(dir.dot(pose.up.normalized())) > 0.999) pose.up = std::abs(dir.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return pose;
}

Eigen::Matrix4f look_at(const CameraPose& pose) {
  const Vec3 f = (pose.target_m - pose.eye_m).normalized();
  const Vec3 s = f.cross(pose.up).normalized();
  const Vec3 u = s.cross(f);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(pose.eye_m);
  m(1, 3) = -u.dot(pose.eye_m);
  m(2, 3) = f.dot(pose.eye_m);
  return m.cast<float>();
}

Eigen::Matrix4f perspective(double fov_y_rad, double aspect, double near_m, double far_m) {
  const double t = 1.0 / std::tan(fov_y_rad / 2);
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = t / aspect;
  m(1, 1) = t;
  m(2, 2) = (far_m + near_m) / (near_m - far_m);
  m(2, 3) = 2 * far_m * near_m / (near_m - far_m);
  m(3, 2) = -1;
  return m.cast<float>();
}

}  // namespace tunesim
