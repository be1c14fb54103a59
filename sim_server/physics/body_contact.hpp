#pragma once
// Body contact: the chassis box against the world (road, embankments, ground), so a car that
// bottoms out or lands on its body scrapes and is stopped instead of passing through.
//
// Contact points: the box's 4 bottom corners and the midpoints of its 2 bottom long edges (a crest
// under the middle of the car), plus its 4 top corners once the car is rolled or pitched past
// ~73 degrees (R_zz < 0.3). Like the tyres, each point's contact plane (closest world point and
// normal, Track::closest_point from a cold start, so no extra state) is found once per tick from
// the state at the start of the tick and frozen for the RK4 stages. A point whose height above the
// world (Track::height_m, closed form) is more than 2 cm + 2 |v| dt cannot touch within the tick
// and is skipped: in one tick it moves |v| dt, and the surface under it rises by at most
// slope * |v| dt with no slope here above 45 degrees.
//
// Force per touching point (penetration p = -(P - q).n, normal speed v_n = v_P.n):
//   F_n = max(0, k p - c v_n),  k = 1e7 N/m, c = 75,000 N s/m;
//   F_t = -v_t min(s, mu F_n / |v_t|), regularised Coulomb, mu = 0.5, s = 20,000 N/(m/s).
// Why these numbers: the body must stop a car that runs nose first into an embankment at
// highway speed within a few centimetres: two corners at 15 m/s normal speed meet
// 2 c v = 2.25 MN, i.e. ~1,900 m/s^2 on 1,200 kg, stopping it in v^2 / 2a = 6 cm. c is 0.7 of
// critical for a quarter of the car, 2 sqrt(k M / 4) = 110,000 N s/m, which leaves a rebound of
// exp(-0.7 pi / sqrt(1 - 0.49)) = 5 % of the impact speed. Stability: the lightest effective mass
// of a corner of the default box is ~184 kg (1/m = 1/M + |r x n|^2 over the inertia), so
// omega dt = sqrt(k / 184) dt = 0.23 (RK4's limit is 2.8) and the damper-clamp rule
// c dt / m_eff = 0.41 < 1; s dt / m_eff = 0.11. At rest on four corners the sag is M g / 4k = 0.3 mm.
#include <array>
#include <cstdint>

#include "sim_server/physics/car_params.hpp"
#include "sim_server/physics/car_state.hpp"
#include "sim_server/physics/track.hpp"

namespace tunesim {

constexpr int kBodyContactPoints = 10;

// Contact planes of the body points for one tick (frozen during the RK4 stages).
struct BodyContactFrame {
  int count = 0;  // points that may touch this tick
  std::array<Vec3, kBodyContactPoints> body_point_m{};   // in the body frame, from the CoM
  std::array<Vec3, kBodyContactPoints> contact_point_m{};
  std::array<Vec3, kBodyContactPoints> contact_normal{};
  uint32_t max_iterations = 0;  // worst closest-point iteration count this tick
  bool converged = true;
};

// The body's candidate contact points in the body frame (bottom first, then top corners).
std::array<Vec3, kBodyContactPoints> body_contact_points_m(const BodyParams& body);

// Finds the contact planes of the points that may touch the world within this tick.
void prepare_body_contact(const CarState& car, const PhysicsParams& p, const Track& track, double dt,
                          BodyContactFrame& frame);

// Adds the body's contact force and torque (about the centre of mass) for the chassis pose
// (pos, R) and velocity (v, w) of one RK4 stage.
void body_ground_forces(const BodyContactFrame& frame, const Vec3& pos, const Mat3& R, const Vec3& v,
                        const Vec3& w, Vec3& force, Vec3& torque);

}  // namespace tunesim
