#include "sim_server/physics/body_contact.hpp"

#include <algorithm>
#include <cmath>

namespace tunesim {
namespace {

constexpr double kStiffnessNPerM = 10000000.0;
constexpr double kDamperNSPerM = 75000.0;
constexpr double kFriction = 0.5;
constexpr double kFrictionSlopeNSPerM = 20000.0;
constexpr int kBottomPoints = 6;

}  // namespace

std::array<Vec3, kBodyContactPoints> body_contact_points_m(const BodyParams& body) {
  const Vec3 h = body.half_extents_m;
  return {Vec3(h.x(), h.y(), -h.z()),  Vec3(h.x(), -h.y(), -h.z()), Vec3(-h.x(), h.y(), -h.z()),
          Vec3(-h.x(), -h.y(), -h.z()), Vec3(0, h.y(), -h.z()),       Vec3(0, -h.y(), -h.z()),
          Vec3(h.x(), h.y(), h.z()),   Vec3(h.x(), -h.y(), h.z()),   Vec3(-h.x(), h.y(), h.z()),
          Vec3(-h.x(), -h.y(), h.z())};
}

void prepare_body_contact(const CarState& car, const PhysicsParams& p, const Track& track, double dt,
                          BodyContactFrame& frame) {
  frame.count = 0;
  frame.max_iterations = 0;
  frame.converged = true;
  const Mat3 R = car.chassis.orientation.toRotationMatrix();
  const std::array<Vec3, kBodyContactPoints> points = body_contact_points_m(p.body);
  const int n = R(2, 2) < 0.3 ? kBodyContactPoints : kBottomPoints;
  for (int i = 0; i < n; ++i) {
    const Vec3 r = R * points[i];
    const Vec3 world = car.chassis.position_m + r;
    const Vec3 vp = car.chassis.velocity_m_per_s + car.chassis.angular_velocity_rad_per_s.cross(r);
    const double reach_m = 0.02 + 2.0 * vp.norm() * dt;
    // One horizontal foot serves the gate and the projection.
    const HorizontalFoot foot = track.horizontal_foot(world);
    if (world.z() - track.height_at_foot_m(foot) > reach_m) continue;
    const ClosestPoint cp = track.project_at_foot(world, foot);
    frame.max_iterations = std::max(frame.max_iterations, cp.iterations);
    frame.converged = frame.converged && cp.converged;
    const int k = frame.count++;
    frame.body_point_m[k] = points[i];
    frame.contact_point_m[k] = cp.point_m;
    frame.contact_normal[k] = cp.normal;
  }
}

void body_ground_forces(const BodyContactFrame& frame, const Vec3& pos, const Mat3& R, const Vec3& v,
                        const Vec3& w, Vec3& force, Vec3& torque) {
  for (int i = 0; i < frame.count; ++i) {
    const Vec3 r = R * frame.body_point_m[i];
    const Vec3& n = frame.contact_normal[i];
    const double pen = -(pos + r - frame.contact_point_m[i]).dot(n);
    if (pen <= 0) continue;
    const Vec3 vp = v + w.cross(r);
    const double vn = vp.dot(n);
    const double fn = std::max(0.0, kStiffnessNPerM * pen - kDamperNSPerM * vn);
    const Vec3 vt = vp - vn * n;
    const double vt_norm = vt.norm();
    Vec3 f = fn * n;
    if (vt_norm > 1e-9) f -= vt * std::min(kFrictionSlopeNSPerM, kFriction * fn / vt_norm);
    force += f;
    torque += r.cross(f);
  }
}

}  // namespace tunesim
