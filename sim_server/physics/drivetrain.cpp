#include "sim_server/physics/drivetrain.hpp"

#include <algorithm>
#include <cmath>

namespace tunesim {

double engine_torque_nm(const DrivetrainParams& d, double rpm) {
  const int n = std::clamp(d.torque_point_count, 0, kMaxTorquePoints);
  if (n <= 0 || rpm >= d.redline_rpm) return 0;
  if (rpm <= d.torque_curve_rpm[0]) return d.torque_curve_nm[0];
  for (int i = 1; i < n; ++i) {
    if (rpm <= d.torque_curve_rpm[i]) {
      const double a = (rpm - d.torque_curve_rpm[i - 1]) / (d.torque_curve_rpm[i] - d.torque_curve_rpm[i - 1]);
      return d.torque_curve_nm[i - 1] + a * (d.torque_curve_nm[i] - d.torque_curve_nm[i - 1]);
    }
  }
  return d.torque_curve_nm[n - 1];
}

double gear_ratio(const DrivetrainParams& d, int gear) {
  if (gear == 0) return 0;
  if (gear < 0) return -d.reverse_ratio * d.final_drive_ratio;
  // Clamped index: a tuning or state from a file never reads outside the array.
  const int index = std::clamp(std::min(gear, d.gear_count), 1, kMaxGears) - 1;
  return d.gear_ratios[index] * d.final_drive_ratio;
}

void begin_shift(DrivetrainState& state, const DrivetrainParams& d, int target) {
  target = std::clamp(target, -1, d.gear_count);
  if (target == state.gear || state.shift_timer_s > 0) return;
  state.target_gear = target;
  state.shift_timer_s = d.shift_delay_s;
  if (d.shift_delay_s <= 0) state.gear = target;
}

WheelTorques update_drivetrain(CarState& car, const PhysicsParams& p, const InputValues& in, double dt,
                               TickReport& report) {
  const DrivetrainParams& d = p.drivetrain;
  DrivetrainState& ds = car.drivetrain;
  if (ds.shift_timer_s > 0) {
    ds.shift_timer_s -= dt;
    if (ds.shift_timer_s <= 0) {
      ds.shift_timer_s = 0;
      ds.gear = ds.target_gear;
      report.events.push_back({SimEventKind::GearShift, -1, static_cast<double>(ds.gear)});
    }
  }
  const double rear_spin = 0.5 * (car.wheels[2].spin_rad_per_s + car.wheels[3].spin_rad_per_s);
  const double ratio = gear_ratio(d, ds.gear);
  const double wheel_rpm = std::abs(rear_spin) * 60.0 / (2 * kPi);
  ds.engine_rpm = std::clamp(wheel_rpm * std::abs(ratio), d.idle_rpm, d.redline_rpm * 1.05);
  // The automatic gearbox decides on the engine speed at the car's road speed, so wheelspin
  // at launch does not make it hunt between gears.
  if (ds.auto_gearbox && ds.shift_timer_s == 0 && ds.gear >= 1) {
    const Vec3 fwd = car.chassis.orientation * Vec3::UnitX();
    const double road_spin = std::abs(car.chassis.velocity_m_per_s.dot(fwd)) / p.tyre.radius_m;
    const double road_rpm = road_spin * std::abs(ratio) * 60.0 / (2 * kPi);
    if (road_rpm > d.shift_up_rpm && ds.gear < d.gear_count) begin_shift(ds, d, ds.gear + 1);
    else if (road_rpm < d.shift_down_rpm && ds.gear > 1) begin_shift(ds, d, ds.gear - 1);
  }
  double wheel_torque = 0;
  if (ds.shift_timer_s == 0 && ds.gear != 0)
    wheel_torque = in.throttle * engine_torque_nm(d, ds.engine_rpm) * ratio * d.drivetrain_efficiency;
  WheelTorques t;
  t.drive_nm = {0, 0, 0.5 * wheel_torque, 0.5 * wheel_torque};
  const double front = std::max(0.0, in.brake * d.brake_torque_front_nm);
  const double rear = std::max(0.0, in.brake * d.brake_torque_rear_nm + in.handbrake * d.handbrake_torque_nm);
  t.brake_max_nm = {front, front, rear, rear};
  return t;
}

BrakeCoefficients brake_coefficients(const TyreParams& t, double dt_s) {
  BrakeCoefficients c;
  const double omega = kBrakeOmegaDt / dt_s;
  c.stiffness_nm_per_rad = t.spin_inertia_kg_m2 * omega * omega;
  c.damper_nm_s_per_rad = kBrakeDampingZ * t.spin_inertia_kg_m2 / dt_s;
  return c;
}

double brake_torque_nm(const BrakeCoefficients& c, double max_nm, double wind_up_rad, double spin_rad_per_s) {
  const double t = -c.stiffness_nm_per_rad * wind_up_rad - c.damper_nm_s_per_rad * spin_rad_per_s;
  return std::clamp(t, -max_nm, max_nm);
}

void release_brake(const BrakeCoefficients& c, double max_nm, double& wind_up_rad) {
  const double hold = c.stiffness_nm_per_rad > 0 ? max_nm / c.stiffness_nm_per_rad : 0.0;
  wind_up_rad = std::clamp(wind_up_rad, -hold, hold);
}

}  // namespace tunesim
