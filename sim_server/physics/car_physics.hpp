#pragma once
// One tick of car physics: contact search, then an RK4 step of the chassis rigid body, the four
// wheels' suspension travel and spin, with the contact planes frozen for the tick.
//
// Model (all SI):
// - Chassis: 6-DOF rigid body of car_mass_kg with box inertia; orientation a unit quaternion.
// - Wheel i: mass m_w moving along the body -z axis a from its mount; suspension length L.
//   m_w L'' = f_s + (F_tyre + m_w g).a - m_w a.(acceleration of the mount point),
//   f_s = k (rest - L) - c L'  (+ compressed spring/damper on the excess outside [min, max]).
//   The chassis feels -f_s a at the mount and the tyre force's part perpendicular to a at the
//   wheel centre; the wheels' perpendicular inertia rides with the chassis (not modelled).
// - Tyre: contact plane from the closest surface point of the wheel centre (Gauss-Newton,
//   warm-started); normal force k_t p - c_t v_n (>= 0) with p = radius - distance; slip force
//   Fx = C_x * v_sx / max(|v_x|, v_low), Fy = -C_a * v_y / max(|v_x|, v_low), limited to mu N.
//   The slip slopes are clamped to m_eff / dt (m_eff = I / r^2 for spin, a quarter car laterally)
//   so that, like the damper clamp, friction never reverses a slip velocity within one step.
// - Drivetrain: engine torque curve * throttle through gear and final drive to the rear wheels
//   (open differential, equal split); torque cut while shifting; brakes act as a torque limited
//   to T_max and to I |w| / dt (never reverses the spin in one step).
// - Blockers: penalty springs on the chassis box against bollards and walls.
#include <cstdint>

#include "sim_server/core/input.hpp"
#include "sim_server/core/tick_inputs.hpp"
#include "sim_server/physics/car_params.hpp"
#include "sim_server/physics/car_state.hpp"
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

// The car at rest at the given pose, suspensions at grounded length, wheels touching the ground.
CarState car_at_rest(const PhysicsParams& p, const Track& track, const Vec3& ground_point_m,
                     double heading_rad);

// Applies one input event to the car (gear changes, gearbox mode). Reset is handled by the world.
void apply_car_event(CarState& car, const PhysicsParams& p, InputEvent e, TickReport& report);

// Advances the car by dt. timings may be null.
void step_car(CarState& car, const PhysicsParams& p, const Track& track, const InputValues& in,
              double dt, TickReport& report, PhysicsTimings* timings = nullptr);

// Engine torque (N m) at rpm from the curve, linear between points, 0 above the redline.
double engine_torque_nm(const DrivetrainParams& d, double rpm);

}  // namespace tunesim
