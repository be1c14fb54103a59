#pragma once
// Helpers for the world tests: placing a moving car, body clearance, mechanical energy.
#include <cmath>

#include "physics_test_support.hpp"
#include "sim_server/physics/car_physics.hpp"
#include "sim_server/physics/drivetrain.hpp"
#include "sim_server/physics/tyre.hpp"

namespace tunesim::testing {

// The car at rest on the world at horizontal offset `lateral_m` from the centreline at u, heading
// rotated by heading_offset_rad from the track's direction, then moving forward at speed_m_per_s
// with its wheels rolling.
inline World moving_car(const Track& track, double u_m, double lateral_m, double heading_offset_rad,
                        double speed_m_per_s) {
  World w = make_world(track, default_physics());
  const CentrelineSample c = track.centreline(u_m);
  const Vec3 n(-std::sin(c.heading_rad), std::cos(c.heading_rad), 0);
  const Vec3 xy = c.position_m + lateral_m * n;
  const double heading = c.heading_rad + heading_offset_rad;
  const Vec3 ground(xy.x(), xy.y(), track.height_m(xy.x(), xy.y()));
  // car_at_rest already stands the car on the local surface normal (a bank) with its heading
  // projected into the surface; tilting it once more would double the bank and put the uphill
  // side of the body into the surface. It moves horizontally along its heading.
  w.car = car_at_rest(w.params, track, ground, heading);
  w.car.chassis.velocity_m_per_s = speed_m_per_s * Vec3(std::cos(heading), std::sin(heading), 0);
  for (auto& wheel : w.car.wheels) wheel.spin_rad_per_s = speed_m_per_s / w.params.tyre.radius_m;
  return w;
}

// Least signed distance of the 8 body corners to the world (negative = inside the surface).
inline double min_corner_clearance_m(const World& w, const Track& track) {
  const Vec3 h = w.params.body.half_extents_m;
  double least = 1e9;
  for (int k = 0; k < 8; ++k) {
    const Vec3 b((k & 1) ? h.x() : -h.x(), (k & 2) ? h.y() : -h.y(), (k & 4) ? h.z() : -h.z());
    const Vec3 p = w.car.chassis.position_m + w.car.chassis.orientation * b;
    least = std::min(least, track.project(p).signed_distance_m);
  }
  return least;
}

inline double kinetic_energy_j(const World& w) {
  const PhysicsParams& p = w.params;
  const ChassisState& c = w.car.chassis;
  const Vec3 w_body = c.orientation.inverse() * c.angular_velocity_rad_per_s;
  double e = 0.5 * p.body.car_mass_kg * c.velocity_m_per_s.squaredNorm() +
             0.5 * w_body.dot(p.body.inertia_kg_m2.cwiseProduct(w_body));
  const Mat3 R = c.orientation.toRotationMatrix();
  const Vec3 axis = -R.col(2);
  for (int i = 0; i < kWheelCount; ++i) {
    const WheelState& wh = w.car.wheels[i];
    const Vec3 rc = R * p.body.mount_m[i] + axis * wh.suspension_length_m;
    const Vec3 vw = c.velocity_m_per_s + c.angular_velocity_rad_per_s.cross(rc) + axis * wh.suspension_velocity_m_per_s;
    e += 0.5 * p.body.wheel_mass_kg * vw.squaredNorm() + 0.5 * p.tyre.spin_inertia_kg_m2 * wh.spin_rad_per_s * wh.spin_rad_per_s;
  }
  return e;
}

// Elastic energy the tyre model stores besides the penetration (tyre.hpp, drivetrain.hpp):
// - the tread is a spring anchored on the ground, F = -k e with k_x = C_x / sigma and
//   k_y = C_a / sigma (sigma = relaxation length = kRelaxationLengthPerRadius r); its work from
//   0 to e is 0.5 k e^2 per direction;
// - the brake while it holds is a torsional spring T = -k_b phi, k_b = I (kBrakeOmegaDt / dt)^2,
//   storing 0.5 k_b phi^2.
// Without them a car braked by a wall or a bollard seems to gain what the treads give back.
inline double tyre_stored_energy_j(const World& w) {
  const PhysicsParams& p = w.params;
  const double sigma = kRelaxationLengthPerRadius * p.tyre.radius_m;
  const double omega = kBrakeOmegaDt / p.tick_dt_s;
  const double kb = p.tyre.spin_inertia_kg_m2 * omega * omega;
  double e = 0;
  for (const WheelState& wh : w.car.wheels) {
    const double kx = p.tyre.longitudinal_stiffness_n / sigma, ky = p.tyre.cornering_stiffness_n_per_rad / sigma;
    e += 0.5 * kx * wh.tread_deflection_x_m * wh.tread_deflection_x_m + 0.5 * ky * wh.tread_deflection_y_m * wh.tread_deflection_y_m;
    e += 0.5 * kb * wh.brake_wind_up_rad * wh.brake_wind_up_rad;
  }
  return e;
}

// Kinetic + gravitational (z from 0) + suspension springs (incl. the stops) + tyre penetration
// + tread and brake springs.
inline double mechanical_energy_j(const World& w) {
  const PhysicsParams& p = w.params;
  const SuspensionParams& s = p.suspension;
  const ChassisState& c = w.car.chassis;
  const double g = p.gravity_m_per_s2;
  double e = kinetic_energy_j(w) + p.body.car_mass_kg * g * c.position_m.z();
  const Mat3 R = c.orientation.toRotationMatrix();
  const Vec3 axis = -R.col(2);
  for (int i = 0; i < kWheelCount; ++i) {
    const WheelState& wh = w.car.wheels[i];
    const double L = wh.suspension_length_m;
    const Vec3 centre = c.position_m + R * p.body.mount_m[i] + axis * L;
    e += p.body.wheel_mass_kg * g * centre.z();
    e += 0.5 * s.elasticity_n_per_m * (s.rest_length_m - L) * (s.rest_length_m - L);
    if (L < s.min_length_m) e += 0.5 * s.compressed_elasticity_n_per_m * (s.min_length_m - L) * (s.min_length_m - L);
    if (L > s.max_length_m) e += 0.5 * s.compressed_elasticity_n_per_m * (L - s.max_length_m) * (L - s.max_length_m);
    const double pen = p.tyre.radius_m - (centre - wh.contact_point_m).dot(wh.contact_normal);
    if (pen > 0) e += 0.5 * p.tyre.contact_stiffness_n_per_m * pen * pen;
  }
  return e + tyre_stored_energy_j(w);
}

inline bool finite_state(const World& w) {
  const ChassisState& c = w.car.chassis;
  bool ok = c.position_m.allFinite() && c.velocity_m_per_s.allFinite() && c.angular_velocity_rad_per_s.allFinite() &&
            c.orientation.coeffs().allFinite();
  for (const auto& wh : w.car.wheels) ok = ok && std::isfinite(wh.suspension_length_m) && std::isfinite(wh.spin_rad_per_s);
  return ok;
}

}  // namespace tunesim::testing
