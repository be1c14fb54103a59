#pragma once
// One tick of car physics: contact search, then an RK4 step of the chassis rigid body, the four
// wheels' suspension travel, spin, tread deflection and brake wind-up, with the contact planes
// frozen for the tick. The parts: suspension.hpp, tyre.hpp, drivetrain.hpp, blockers.hpp, the
// clamp rule in clamp_limits.hpp; the integration and the equations of motion in car_physics.cpp.
//
// Equations of motion (all SI, world frame; M car_mass_kg, m_w wheel_mass_kg, a = -z_body the
// suspension axis, shared by the four wheels):
// - Wheel i: centre C = mount + a L; along a it moves on its own,
//     m_w (a . acc_C) = f_s + (F_tyre + m_w g) . a
//   (acc_C from the chassis motion plus L''); perpendicular to a it moves with the chassis, so the
//   chassis' translational inertia is M along a and M + 4 m_w perpendicular to it, and each wheel's
//   inertial force -m_w acc_perp acts at its centre (so the wheels' height counts in weight transfer).
// - Tyre force F_tyre at the contact patch P = C - r n (tyre.hpp). Split as F_tyre at C plus the
//   couple (P - C) x F_tyre: the couple's component about the axle e_axle spins the wheel, the rest
//   goes into the chassis through the bearing; F_tyre's part along a goes through the spring, the
//   rest into the chassis at C.
// - Spin: I spin' = T_drive + T_brake + ((P - C) x F_tyre) . e_axle; the chassis feels
//   -(T_drive + T_brake) e_axle (differential on the body, brake caliper on the upright). In steady
//   state the chassis therefore feels exactly F_tyre at P: the whole car is a rigid body loaded at
//   the contact patches, which gives the rigid-car weight transfer a (M h + 4 m_w r) / L per wheel.
// - Chassis rotation: Euler's equations with the box inertia (the wheels' rotational inertia about
//   the chassis axes is not added). Aerodynamic drag -k |v| v at the centre of mass.
// - Blockers: blockers.hpp.
// Known limits: the contact plane is frozen for the tick; the wheels' own rotational inertia
// about axes other than the axle and the gyroscopic terms of spin are not modelled.
#include <cstdint>

#include "sim_server/physics/input.hpp"
#include "sim_server/physics/tick_inputs.hpp"
#include "sim_server/physics/car_params.hpp"
#include "sim_server/physics/car_state.hpp"
#include "sim_server/physics/drivetrain.hpp"
#include "sim_server/physics/track.hpp"

namespace tunesim {

// Time spent per phase of the last tick (ns); filled only when asked for (bench).
struct PhysicsTimings {
  int64_t contact_ns = 0;
  int64_t forces_ns = 0;
  int64_t integration_ns = 0;
};

constexpr uint32_t kNewtonMaxIterations = 20;
constexpr double kNewtonToleranceM = 1e-10;

// The car at rest at ground_point_m (a point on the surface) heading heading_rad: body z along the
// local surface normal n, heading projected into the surface, each suspension at the length where
// its spring carries the quarter car's weight component along n (the grounded length on flat
// ground), tyres deflected by their static load, and each tread deflected by the lateral share of
// the weight's component along the surface so that the car is in equilibrium where it is placed.
CarState car_at_rest(const PhysicsParams& p, const Track& track, const Vec3& ground_point_m,
                     double heading_rad);

// Applies one input event to the car (gear changes, gearbox mode). Reset is handled by the world.
void apply_car_event(CarState& car, const PhysicsParams& p, InputEvent e, TickReport& report);

// Advances the car by dt. timings may be null.
void step_car(CarState& car, const PhysicsParams& p, const Track& track, const InputValues& in,
              double dt, TickReport& report, PhysicsTimings* timings = nullptr);

}  // namespace tunesim
