#include "sim_server/render/debug_scene.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace tunesim {

namespace {

constexpr double kWheelWidthM = 0.25;
constexpr double kSuspensionRadiusM = 0.045;

SolidInstance instance(const Eigen::Matrix4d& model, const Eigen::Vector4f& color, float stripes = 0) {
  SolidInstance s;
  const Eigen::Matrix4f m = model.cast<float>();
  std::copy(m.data(), m.data() + 16, s.model);
  for (int i = 0; i < 4; ++i) s.color[i] = color[i];
  s.stripes = stripes;
  return s;
}

Eigen::Matrix4d trs(const Vec3& t, const Mat3& r, const Vec3& scale) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 3>(0, 0) = r * scale.asDiagonal();
  m.block<3, 1>(0, 3) = t;
  return m;
}

// Rotation taking the unit y axis to direction d (unit).
Mat3 rotation_y_to(const Vec3& d) {
  return Quat::FromTwoVectors(Vec3::UnitY(), d).toRotationMatrix();
}

// Cylinder of this radius between a and b.
Eigen::Matrix4d segment_model(const Vec3& a, const Vec3& b, double radius_m) {
  const Vec3 d = b - a;
  const double len = d.norm();
  const Vec3 dir = len > 1e-9 ? Vec3(d / len) : Vec3::UnitZ();
  return trs(0.5 * (a + b), rotation_y_to(dir), Vec3(radius_m, std::max(len, 1e-4), radius_m));
}

void push_line(std::vector<LineVertex>& out, const Vec3& a, const Vec3& b, const Eigen::Vector4f& c) {
  for (const Vec3* p : {&a, &b}) {
    LineVertex v;
    for (int i = 0; i < 3; ++i) v.position[i] = static_cast<float>((*p)[i]);
    for (int i = 0; i < 4; ++i) v.color[i] = c[i];
    out.push_back(v);
  }
}

}  // namespace

Eigen::Vector4f suspension_color(double length_m, double min_length_m, double max_length_m) {
  using namespace debug_colors;
  if (length_m < min_length_m || length_m > max_length_m || max_length_m <= min_length_m) return kOutsideTravel;
  const double c = (max_length_m - length_m) / (max_length_m - min_length_m);  // 0 extended .. 1 compressed
  if (c < 0.5) return kExtended + static_cast<float>(c / 0.5) * (kHalf - kExtended);
  return kHalf + static_cast<float>((c - 0.5) / 0.5) * (kCompressed - kHalf);
}

double debug_shape_scale(double eye_distance_m) { return std::max(1.0, eye_distance_m / 10.0); }

namespace {

constexpr float kUnlit = -1.0f;  // solid.frag: flat colour

// The travel gauge beside one wheel: a dark rail spanning the whole travel [min, max], a fill
// from the extended end up to the current compression in the compression colour, and a white
// tick at the current length (the whole gauge magenta outside the travel). It faces the eye:
// upright (compressed end up) unless the eye looks along the suspension, then lying outward
// from the wheel (compressed end outermost), so it reads from behind and from above alike.
void add_travel_gauge(DebugScene& s, const Vec3& wheel_centre_m, const Vec3& up, const Vec3& outward,
                      const Vec3& eye_m, double k, double length_m, double min_m, double max_m) {
  using namespace debug_colors;
  const double rail_len = 1.2 * k, width = 0.22 * k, depth = 0.08 * k, gap = 0.12 * k;
  Vec3 f = wheel_centre_m - eye_m;
  f = f.norm() > 1e-9 ? Vec3(f.normalized()) : Vec3(-up);
  const Vec3 up_seen = up - up.dot(f) * f;
  Vec3 g, centre;
  const double out_face = 0.5 * kWheelWidthM + gap + 0.5 * width;
  if (up_seen.norm() > 0.5) {
    g = up_seen.normalized();
    // From just below the wheel centre upwards, so the road does not hide its lower end.
    centre = wheel_centre_m + out_face * outward + (0.5 * rail_len - 0.15 * k) * up;
  } else {
    const Vec3 out_seen = outward - outward.dot(f) * f;
    g = out_seen.norm() > 1e-6 ? Vec3(out_seen.normalized()) : outward;
    centre = wheel_centre_m + (0.5 * kWheelWidthM + gap + 0.5 * rail_len) * outward;
  }
  Vec3 wa = f.cross(g);
  wa = wa.norm() > 1e-9 ? Vec3(wa.normalized()) : outward.cross(g).normalized();
  Mat3 rot;
  rot.col(0) = g;
  rot.col(1) = wa;
  rot.col(2) = g.cross(wa);
  const bool outside = length_m < min_m || length_m > max_m || max_m <= min_m;
  const double c = outside ? 1.0 : std::clamp((max_m - length_m) / (max_m - min_m), 0.0, 1.0);
  const Vec3 ext_end = centre - 0.5 * rail_len * g;
  s.boxes.push_back(instance(trs(centre, rot, Vec3(0.5 * rail_len + 0.02 * k, 0.5 * width, 0.5 * depth)), kGaugeRail,
                             kUnlit));
  const Eigen::Vector4f fill = suspension_color(length_m, min_m, max_m);
  if (c * rail_len > 1e-3)
    s.boxes.push_back(instance(trs(ext_end + 0.5 * c * rail_len * g, rot, Vec3(0.5 * c * rail_len, 0.32 * width, 0.8 * depth)),
                               fill, kUnlit));
  s.boxes.push_back(instance(trs(ext_end + c * rail_len * g, rot, Vec3(0.03 * k, 0.8 * width, 1.0 * depth)),
                             outside ? kOutsideTravel : kGaugeTick, kUnlit));
}

}  // namespace

DebugScene build_debug_scene(const World& world, const SceneGeometry& geometry, const Vec3& eye_m) {
  using namespace debug_colors;
  DebugScene s;
  const auto& chassis = world.car.chassis;
  const auto& p = world.params;
  const Mat3 r = chassis.orientation.normalized().toRotationMatrix();
  const Vec3 he = p.body.half_extents_m;
  const double k = debug_shape_scale((eye_m - chassis.position_m).norm());

  // Chassis box (translucent so suspension and wheels show through) and a nose marker.
  s.translucent_boxes.push_back(
      instance(trs(chassis.position_m, r, he), Eigen::Vector4f(0.15f, 0.75f, 0.95f, 0.55f)));
  const Vec3 nose = chassis.position_m + r * Vec3(0.8 * he.x(), 0, he.z() + 0.06);
  s.boxes.push_back(instance(trs(nose, r, Vec3(0.2 * he.x(), 0.3 * he.y(), 0.06)), kNose));
  // Clamp marker: a red diamond over the roof once a damper clamp has bound (since the reset).
  if (world.car.counters.damper_clamp_hits > 0) {
    const Mat3 diamond = r * Eigen::AngleAxisd(kPi / 4, Vec3::UnitZ()).toRotationMatrix();
    s.boxes.push_back(instance(trs(chassis.position_m + r * Vec3(-0.2 * he.x(), 0, he.z() + 0.1 + 0.08 * k), diamond,
                                   Vec3(0.3 * k, 0.3 * k, 0.08 * k)),
                               kClamp, kUnlit));
  }

  const Vec3 axis = r * Vec3(0, 0, -1);  // suspension axis, world
  for (int i = 0; i < kWheelCount; ++i) {
    const WheelState& w = world.car.wheels[i];
    const Vec3 mount = chassis.position_m + r * p.body.mount_m[i];
    const Vec3 centre = mount + axis * w.suspension_length_m;
    const Mat3 wheel_r = r * Eigen::AngleAxisd(w.steer_angle_rad, Vec3::UnitZ()).toRotationMatrix() *
                         Eigen::AngleAxisd(w.spin_angle_rad, Vec3::UnitY()).toRotationMatrix();
    const double radius = p.tyre.radius_m;
    const bool sliding = w.in_contact && w.sliding;
    s.cylinders.push_back(instance(trs(centre, wheel_r, Vec3(radius, kWheelWidthM, radius)),
                                   sliding ? kSlidingTyre : Eigen::Vector4f(0.12f, 0.12f, 0.14f, 1), 8.0f));
    s.cylinders.push_back(instance(segment_model(mount, centre, kSuspensionRadiusM),
                                   suspension_color(w.suspension_length_m, p.suspension.min_length_m,
                                                    p.suspension.max_length_m)));
    const Vec3 outward = r * Vec3(0, p.body.mount_m[i].y() >= 0 ? 1.0 : -1.0, 0);
    add_travel_gauge(s, centre, -axis, outward, eye_m, k, w.suspension_length_m, p.suspension.min_length_m,
                     p.suspension.max_length_m);
    if (w.in_contact) {
      // A pin: the contact point and its normal, white in grip, orange when sliding.
      const Eigen::Vector4f pin = w.sliding ? kContactSliding : kContact;
      s.overlay_spheres.push_back(instance(trs(w.contact_point_m, Mat3::Identity(), Vec3::Constant(0.12 * k)), pin, kUnlit));
      push_line(s.normal_lines, w.contact_point_m, w.contact_point_m + 0.6 * k * w.contact_normal, pin);
    }
  }

  // Trails: oldest to newest per wheel; a segment is airborne-coloured when its end point is.
  const TrailState& t = world.trails;
  const uint32_t count = std::min<uint32_t>(t.count, kTrailCapacity);
  const Eigen::Vector4f grounded = kTrail, airborne = kTrailAirborne;
  for (int wheel = 0; wheel < kWheelCount; ++wheel)
    for (uint32_t k = 1; k < count; ++k) {
      const uint32_t i0 = (t.next + kTrailCapacity - count + k - 1) % kTrailCapacity;
      const uint32_t i1 = (t.next + kTrailCapacity - count + k) % kTrailCapacity;
      const TrailPoint& a = t.points[wheel][i0];
      const TrailPoint& b = t.points[wheel][i1];
      push_line(s.trail_lines, a.position_m + Vec3(0, 0, 0.02), b.position_m + Vec3(0, 0, 0.02),
                b.airborne ? airborne : grounded);
    }

  // Blockers.
  for (const Bollard& b : geometry.bollards)
    s.cylinders.push_back(instance(trs(b.position_m + Vec3(0, 0, 0.5 * b.height_m), rotation_y_to(Vec3::UnitZ()),
                                       Vec3(b.radius_m, b.height_m, b.radius_m)),
                                   Eigen::Vector4f(1.0f, 0.55f, 0.1f, 1), 6.0f));
  for (const WallPiece& wp : geometry.walls) {
    Vec3 d = wp.b_m - wp.a_m;
    d.z() = 0;
    const double len = d.norm();
    if (len < 1e-6) continue;
    const Vec3 x = d / len, z = Vec3::UnitZ(), y = z.cross(x);
    Mat3 rot;
    rot.col(0) = x;
    rot.col(1) = y;
    rot.col(2) = z;
    const Vec3 centre = 0.5 * (wp.a_m + wp.b_m) + Vec3(0, 0, 0.5 * wp.height_m) - 0.15 * wp.normal_xy;
    s.boxes.push_back(instance(trs(centre, rot, Vec3(0.5 * len + 0.02, 0.15, 0.5 * wp.height_m)),
                               Eigen::Vector4f(0.75f, 0.3f, 0.85f, 1)));
  }
  return s;
}

}  // namespace tunesim
