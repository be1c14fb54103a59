#pragma once
// Vector and quaternion types used by the sim path (Eigen, fixed size, no heap).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace tunesim {
using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;
using Mat3 = Eigen::Matrix3d;
constexpr double kPi = 3.14159265358979323846;
}  // namespace tunesim
