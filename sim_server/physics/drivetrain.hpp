#pragma once
// Engine, gearbox, open differential and brakes.
//
// Drive: T_wheel = throttle * T_engine(rpm) * gear ratio * final drive * efficiency, split equally
// between the rear wheels (open differential on the body); cut while a shift is in progress. The
// differential is mounted on the chassis, so the chassis feels -T_drive about each driven axle.
//
// Brake: a friction pair between the wheel and its upright. While it holds it is a stiff torsional
// spring-damper on the wind-up angle phi (phi' = spin, the wheel's rotation relative to the upright):
//   T_b = -k_b phi - c_b spin,  |T_b| <= T_max (beyond: the pads slip, T_b on the limit and phi
//   released to |k_b phi| <= T_max after the tick). So a braked wheel really stops (spin 0 at rest)
//   when T_max exceeds what the tyre demands. The chassis feels -T_b about the axle.
//   k_b = I (kBrakeOmegaDt / dt)^2, c_b = kBrakeDampingZ I / dt: damping ratio 0.5, and with the
//   tread damper (z <= 1) the spin's damping stays inside the RK4 margin (clamp_limits.hpp).
#include <array>

#include "sim_server/physics/input.hpp"
#include "sim_server/physics/tick_inputs.hpp"
#include "sim_server/physics/car_params.hpp"
#include "sim_server/physics/car_state.hpp"

namespace tunesim {

constexpr double kBrakeOmegaDt = 0.5;
constexpr double kBrakeDampingZ = 0.5;

// Engine torque (N m) at rpm from the curve, linear between points, 0 above the redline.
double engine_torque_nm(const DrivetrainParams& d, double rpm);

// Overall ratio (gearbox times final drive) of a gear; -1 reverse, 0 neutral.
double gear_ratio(const DrivetrainParams& d, int gear);

// Starts a shift to target (ignored while one is in progress).
void begin_shift(DrivetrainState& state, const DrivetrainParams& d, int target);

struct WheelTorques {
  std::array<double, kWheelCount> drive_nm{};      // from the differential, + drives forward
  std::array<double, kWheelCount> brake_max_nm{};  // T_max of each brake (>= 0)
};
// Advances the gearbox by dt, sets the engine speed and returns this tick's torques.
WheelTorques update_drivetrain(CarState& car, const PhysicsParams& p, const InputValues& in, double dt,
                               TickReport& report);

struct BrakeCoefficients {
  double stiffness_nm_per_rad = 0;
  double damper_nm_s_per_rad = 0;
};
BrakeCoefficients brake_coefficients(const TyreParams& t, double dt_s);

// T_b for wind-up phi and spin, limited to max_nm.
double brake_torque_nm(const BrakeCoefficients& c, double max_nm, double wind_up_rad, double spin_rad_per_s);

// After the tick: keeps |k_b phi| <= max_nm (phi = 0 with the brake off).
void release_brake(const BrakeCoefficients& c, double max_nm, double& wind_up_rad);

}  // namespace tunesim
