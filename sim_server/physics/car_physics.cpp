#include "sim_server/physics/car_physics.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "sim_server/physics/body_contact.hpp"

namespace tunesim {
namespace {

// RK4 state: position(3) quaternion wxyz(4) velocity(3) angular velocity(3) L(4) L'(4) spin(4).
constexpr int kDim = 25;
constexpr int kPos = 0, kQuat = 3, kVel = 7, kAng = 10, kLen = 13, kLenVel = 17, kSpin = 21;
using StateVec = Eigen::Matrix<double, kDim, 1>;

constexpr int kMaxBlockerCandidates = 16;
struct BlockerCandidate {
  bool is_bollard;
  int index;
};

// Everything frozen for the duration of one tick.
struct TickContext {
  const PhysicsParams& p;
  const Track& track;
  double dt;
  std::array<Vec3, kWheelCount> contact_point;
  std::array<Vec3, kWheelCount> contact_normal;
  std::array<double, kWheelCount> steer_rad;
  std::array<Vec3, kWheelCount> steer_forward_body;  // (cos, sin, 0) of the steer angle
  std::array<double, kWheelCount> drive_torque_nm;
  std::array<double, kWheelCount> brake_torque_nm;
  double suspension_mass_eff_kg;  // reduced mass of quarter car and wheel
  std::array<BlockerCandidate, kMaxBlockerCandidates> blockers;
  int blocker_count = 0;
  BodyContactFrame body;  // body points' contact planes for this tick
};

// Per-wheel outputs of a derivative evaluation, kept from the first RK4 stage for the state.
struct WheelOutputs {
  double normal_force_n = 0, slip_ratio = 0, slip_angle_rad = 0;
  bool sliding = false, clamp_hit = false;
};
struct Outputs {
  std::array<WheelOutputs, kWheelCount> wheels;
  bool blocker_contact = false;
  double blocker_normal_speed_m_per_s = 0;
};

int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch()).count();
}

Vec3 seg3(const StateVec& y, int i) { return Vec3(y[i], y[i + 1], y[i + 2]); }
void put3(StateVec& y, int i, const Vec3& v) { y[i] = v.x(); y[i + 1] = v.y(); y[i + 2] = v.z(); }

// Penalty contact of one chassis point against a blocker with outward normal n (horizontal).
Vec3 blocker_force(double penetration_m, const Vec3& n, const Vec3& point_velocity) {
  constexpr double kStiffness = 1000000.0;  // N/m
  // ~0.7 of critical for the whole car: a hit barely bounces (the seed's erratic bounces), and
  // c dt / m_eff stays below 1 even for a corner hit (m_eff ~ 300 kg).
  constexpr double kDamper = 50000.0;      // N s/m
  constexpr double kFriction = 0.3;
  constexpr double kFrictionSlope = 4000.0;  // N per m/s of sliding, regularised Coulomb
  const double vn = point_velocity.dot(n);
  const double fn = std::max(0.0, kStiffness * penetration_m - kDamper * vn);
  Vec3 vt = point_velocity - vn * n;
  vt.z() = 0;
  const double vt_norm = vt.norm();
  Vec3 f = fn * n;
  if (vt_norm > 1e-9) f -= vt * std::min(kFrictionSlope, kFriction * fn / vt_norm);
  return f;
}

// Force and torque (about the centre of mass) from all blocker candidates.
void blocker_forces(const TickContext& ctx, const Vec3& pos, const Mat3& R, const Vec3& v,
                    const Vec3& w, Vec3& force, Vec3& torque, Outputs* out) {
  const BodyParams& b = ctx.p.body;
  const Vec3 h = b.half_extents_m;
  for (int k = 0; k < ctx.blocker_count; ++k) {
    const BlockerCandidate& c = ctx.blockers[k];
    if (c.is_bollard) {
      const Bollard& bo = ctx.track.bollards()[c.index];
      // Closest point of the box's mid-height footprint to the bollard axis, in the body frame.
      const Vec3 rel_body = R.transpose() * (bo.position_m - pos);
      const bool inside = std::abs(rel_body.x()) <= h.x() && std::abs(rel_body.y()) <= h.y();
      Vec3 q_body(std::clamp(rel_body.x(), -h.x(), h.x()), std::clamp(rel_body.y(), -h.y(), h.y()), 0.0);
      Vec3 n;
      double pen;
      if (inside) {
        // A fast hit pushed the axis past the box edge: push out through the nearest edge, so a
        // deep penetration never lets the car through.
        const double exit_x = h.x() - std::abs(rel_body.x()), exit_y = h.y() - std::abs(rel_body.y());
        const double sx = rel_body.x() < 0 ? -1.0 : 1.0, sy = rel_body.y() < 0 ? -1.0 : 1.0;
        Vec3 n_body(0, 0, 0);
        if (exit_x < exit_y) { q_body.x() = sx * h.x(); n_body.x() = -sx; pen = bo.radius_m + exit_x; }
        else { q_body.y() = sy * h.y(); n_body.y() = -sy; pen = bo.radius_m + exit_y; }
        n = R * n_body;
        n.z() = 0;
        n.normalize();
      }
      const Vec3 rq = R * q_body;
      const Vec3 q = pos + rq;
      if (q.z() > bo.position_m.z() + bo.height_m || q.z() < bo.position_m.z() - 0.5) continue;
      if (!inside) {
        Vec3 d = q - bo.position_m;
        d.z() = 0;
        const double dist = d.norm();
        if (dist >= bo.radius_m || dist < 1e-12) continue;
        n = d / dist;
        pen = bo.radius_m - dist;
      }
      const Vec3 vp = v + w.cross(rq);
      const Vec3 f = blocker_force(pen, n, vp);
      force += f;
      torque += rq.cross(f);
      if (out) { out->blocker_contact = true; out->blocker_normal_speed_m_per_s = std::max(out->blocker_normal_speed_m_per_s, -vp.dot(n)); }
    } else {
      const WallPiece& wp = ctx.track.wall_pieces()[c.index];
      const Vec3 ab = wp.b_m - wp.a_m;
      const double ab2 = ab.x() * ab.x() + ab.y() * ab.y();
      for (int corner = 0; corner < 8; ++corner) {
        const Vec3 cb((corner & 1) ? h.x() : -h.x(), (corner & 2) ? h.y() : -h.y(), (corner & 4) ? h.z() : -h.z());
        const Vec3 rc = R * cb;
        const Vec3 pt = pos + rc;
        const Vec3 ap = pt - wp.a_m;
        const double t = (ap.x() * ab.x() + ap.y() * ab.y()) / ab2;
        if (t < 0 || t > 1) continue;
        const double side = ap.x() * wp.normal_xy.x() + ap.y() * wp.normal_xy.y();
        const double pen = -side;
        if (pen <= 0 || pen > 1.0) continue;
        const double wall_z = wp.a_m.z() + t * ab.z();
        if (pt.z() > wall_z + wp.height_m) continue;
        const Vec3 vp = v + w.cross(rc);
        const Vec3 f = blocker_force(pen, wp.normal_xy, vp);
        force += f;
        torque += rc.cross(f);
        if (out) { out->blocker_contact = true; out->blocker_normal_speed_m_per_s = std::max(out->blocker_normal_speed_m_per_s, -vp.dot(wp.normal_xy)); }
      }
    }
  }
}

// dy/dt of the RK4 state.
void derivative(const StateVec& y, const TickContext& ctx, StateVec& dy, Outputs* out) {
  const PhysicsParams& p = ctx.p;
  const BodyParams& body = p.body;
  const SuspensionParams& s = p.suspension;
  const TyreParams& t = p.tyre;
  const double m_w = body.wheel_mass_kg;
  const Vec3 g(0, 0, -p.gravity_m_per_s2);

  const Vec3 pos = seg3(y, kPos);
  const Quat q(y[kQuat], y[kQuat + 1], y[kQuat + 2], y[kQuat + 3]);
  const Vec3 v = seg3(y, kVel);
  const Vec3 w = seg3(y, kAng);
  const Mat3 R = q.normalized().toRotationMatrix();
  const Vec3 axis = -R.col(2);  // suspension axis, pointing from mount to wheel

  const double damper_limit = ctx.suspension_mass_eff_kg / ctx.dt;
  const double spin_mass_eff = t.spin_inertia_kg_m2 / (t.radius_m * t.radius_m);
  const double long_slope_limit = 1.0 / (1.0 / spin_mass_eff + 4.0 / body.car_mass_kg) / ctx.dt;
  const double lat_slope_limit = 0.25 * body.car_mass_kg / ctx.dt;

  std::array<Vec3, kWheelCount> wheel_force, wheel_torque, r_mount;
  std::array<double, kWheelCount> axial_force, susp_force, tyre_fx;
  for (int i = 0; i < kWheelCount; ++i) {
    const double L = y[kLen + i], Ld = y[kLenVel + i], spin = y[kSpin + i];
    r_mount[i] = R * body.mount_m[i];
    const Vec3 rc = r_mount[i] + axis * L;
    const Vec3 vc = v + w.cross(rc) + axis * Ld;

    // Suspension: spring + damper, plus the compressed pair on the excess outside the range.
    double damper = s.damper_n_s_per_m;
    double fs = s.elasticity_n_per_m * (s.rest_length_m - L);
    if (L < s.min_length_m) {
      fs += s.compressed_elasticity_n_per_m * (s.min_length_m - L);
      damper += s.compressed_damper_n_s_per_m;
    } else if (L > s.max_length_m) {
      fs -= s.compressed_elasticity_n_per_m * (L - s.max_length_m);
      damper += s.compressed_damper_n_s_per_m;
    }
    if (damper > damper_limit) {
      damper = damper_limit;
      if (out) out->wheels[i].clamp_hit = true;
    }
    fs -= damper * Ld;

    // Tyre against the contact plane found at the start of the tick.
    Vec3 ft(0, 0, 0);
    double fx = 0;
    const Vec3& n = ctx.contact_normal[i];
    const double dist = (pos + rc - ctx.contact_point[i]).dot(n);
    const double pen = t.radius_m - dist;
    if (pen > 0) {
      const double vn = vc.dot(n);
      const double normal = std::max(0.0, t.contact_stiffness_n_per_m * pen - t.contact_damper_n_s_per_m * vn);
      const Vec3 fwd_world = R * ctx.steer_forward_body[i];
      Vec3 f = fwd_world - n * fwd_world.dot(n);
      f.normalize();
      const Vec3 side = n.cross(f);
      const double vx = vc.dot(f), vy = vc.dot(side);
      const double denom = std::max(std::abs(vx), t.low_speed_m_per_s);
      const double slope_x = std::min(t.longitudinal_stiffness_n / denom, long_slope_limit);
      const double slope_y = std::min(t.cornering_stiffness_n_per_rad / denom, lat_slope_limit);
      const double vsx = spin * t.radius_m - vx;
      fx = slope_x * vsx;
      double fy = -slope_y * vy;
      const double fmax = t.friction_coefficient * normal;
      const double mag = std::sqrt(fx * fx + fy * fy);
      bool sliding = false;
      if (mag > fmax) {
        const double scale = mag > 0 ? fmax / mag : 0;
        fx *= scale;
        fy *= scale;
        sliding = normal > 0;
      }
      ft = normal * n + fx * f + fy * side;
      if (out) {
        out->wheels[i].normal_force_n = normal;
        out->wheels[i].slip_ratio = vsx / denom;
        out->wheels[i].slip_angle_rad = std::atan2(vy, std::max(std::abs(vx), 1e-3));
        out->wheels[i].sliding = sliding;
      }
    }
    tyre_fx[i] = fx;
    const Vec3 f_ext = ft + m_w * g;
    axial_force[i] = f_ext.dot(axis);
    susp_force[i] = fs;
    const Vec3 f_perp = f_ext - axial_force[i] * axis;
    const Vec3 f_mount = -fs * axis;
    wheel_force[i] = f_mount + f_perp;
    wheel_torque[i] = r_mount[i].cross(f_mount) + rc.cross(f_perp);
  }

  // Pairwise sums keep the left/right mirror exact in floating point.
  Vec3 force = (wheel_force[0] + wheel_force[1]) + (wheel_force[2] + wheel_force[3]);
  Vec3 torque = (wheel_torque[0] + wheel_torque[1]) + (wheel_torque[2] + wheel_torque[3]);
  force += body.car_mass_kg * g - body.drag_coefficient_n_s2_per_m2 * v.norm() * v;
  if (ctx.blocker_count > 0) blocker_forces(ctx, pos, R, v, w, force, torque, out);
  body_ground_forces(ctx.body, pos, R, v, w, force, torque);

  const Vec3 acc = force / body.car_mass_kg;
  // Euler's equations in the body frame: I dw_b/dt = tau_b - w_b x (I w_b).
  const Vec3 w_body = R.transpose() * w;
  const Vec3 tau_body = R.transpose() * torque;
  const Vec3 I = body.inertia_kg_m2;
  const Vec3 alpha_body = (tau_body - w_body.cross(I.cwiseProduct(w_body))).cwiseQuotient(I);
  const Vec3 alpha = R * alpha_body;

  put3(dy, kPos, v);
  const Quat qdot = Quat(0, 0.5 * w.x(), 0.5 * w.y(), 0.5 * w.z()) * q;
  dy[kQuat] = qdot.w(); dy[kQuat + 1] = qdot.x(); dy[kQuat + 2] = qdot.y(); dy[kQuat + 3] = qdot.z();
  put3(dy, kVel, acc);
  put3(dy, kAng, alpha);
  const Vec3 w_axis = w.cross(axis);
  for (int i = 0; i < kWheelCount; ++i) {
    const double L = y[kLen + i];
    const Vec3 rm = r_mount[i];
    const Vec3 mount_acc = acc + alpha.cross(rm) + w.cross(w.cross(rm));
    dy[kLen + i] = y[kLenVel + i];
    dy[kLenVel + i] = (susp_force[i] + axial_force[i]) / m_w - axis.dot(mount_acc) + w_axis.squaredNorm() * L;
    // Brakes: limited to the torque that stops the wheel within one step.
    const double spin = y[kSpin + i];
    const double brake_limit = ctx.brake_torque_nm[i];
    const double brake = -std::clamp(spin * t.spin_inertia_kg_m2 / ctx.dt, -brake_limit, brake_limit);
    dy[kSpin + i] = (ctx.drive_torque_nm[i] + brake - tyre_fx[i] * t.radius_m) / t.spin_inertia_kg_m2;
  }
}

double gear_ratio(const DrivetrainParams& d, int gear) {
  if (gear == 0) return 0;
  if (gear < 0) return -d.reverse_ratio * d.final_drive_ratio;
  // Clamped index: a tuning or state from a file never reads outside the array.
  const int index = std::clamp(std::min(gear, d.gear_count), 1, kMaxGears) - 1;
  return d.gear_ratios[index] * d.final_drive_ratio;
}

void begin_shift(DrivetrainState& dt_state, const DrivetrainParams& d, int target) {
  target = std::clamp(target, -1, d.gear_count);
  if (target == dt_state.gear || dt_state.shift_timer_s > 0) return;
  dt_state.target_gear = target;
  dt_state.shift_timer_s = d.shift_delay_s;
  if (d.shift_delay_s <= 0) dt_state.gear = target;
}

// Gearbox, engine speed and the torques for this tick.
void update_drivetrain(CarState& car, const PhysicsParams& p, const InputValues& in, double dt,
                       TickContext& ctx, TickReport& report) {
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
  ctx.drive_torque_nm = {0, 0, 0.5 * wheel_torque, 0.5 * wheel_torque};
  const double front = in.brake * d.brake_torque_front_nm;
  const double rear = in.brake * d.brake_torque_rear_nm + in.handbrake * d.handbrake_torque_nm;
  ctx.brake_torque_nm = {front, front, rear, rear};
}

void find_blocker_candidates(const CarState& car, const PhysicsParams& p, const Track& track, TickContext& ctx) {
  const Vec3 pos = car.chassis.position_m;
  const double reach = p.body.half_extents_m.head<2>().norm() + 3.0;
  ctx.blocker_count = 0;
  const auto& bollards = track.bollards();
  for (int i = 0; i < static_cast<int>(bollards.size()) && ctx.blocker_count < kMaxBlockerCandidates; ++i) {
    const Vec3 d = bollards[i].position_m - pos;
    const double r = reach + bollards[i].radius_m;
    if (d.x() * d.x() + d.y() * d.y() < r * r) ctx.blockers[ctx.blocker_count++] = {true, i};
  }
  const auto& walls = track.wall_pieces();
  for (int i = 0; i < static_cast<int>(walls.size()) && ctx.blocker_count < kMaxBlockerCandidates; ++i) {
    // Cheap reject on the piece's bounding box, grown by the reach.
    if (pos.x() < walls[i].min_xy_m.x() - reach || pos.x() > walls[i].max_xy_m.x() + reach ||
        pos.y() < walls[i].min_xy_m.y() - reach || pos.y() > walls[i].max_xy_m.y() + reach)
      continue;
    const Vec3 ab = walls[i].b_m - walls[i].a_m;
    const Vec3 ap = pos - walls[i].a_m;
    const double t = std::clamp((ap.x() * ab.x() + ap.y() * ab.y()) / (ab.x() * ab.x() + ab.y() * ab.y()), 0.0, 1.0);
    const Vec3 c = walls[i].a_m + t * ab;
    const double dx = pos.x() - c.x(), dy = pos.y() - c.y();
    if (dx * dx + dy * dy < reach * reach) ctx.blockers[ctx.blocker_count++] = {false, i};
  }
}

}  // namespace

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

CarState car_at_rest(const PhysicsParams& p, const Track& track, const Vec3& ground_point_m, double heading_rad) {
  CarState car;
  const SuspensionParams& s = p.suspension;
  // Static tyre deflection under the quarter load plus the wheel's own weight.
  const double load = (0.25 * p.body.car_mass_kg + p.body.wheel_mass_kg) * p.gravity_m_per_s2;
  const double deflection = load / p.tyre.contact_stiffness_n_per_m;
  const double mount_height = p.tyre.radius_m - deflection + s.grounded_length_m;
  car.chassis.orientation = Quat(Eigen::AngleAxisd(heading_rad, Vec3::UnitZ()));
  car.chassis.position_m = ground_point_m + Vec3(0, 0, mount_height - p.body.mount_m[0].z());
  for (int i = 0; i < kWheelCount; ++i) {
    WheelState& w = car.wheels[i];
    w.suspension_length_m = s.grounded_length_m;
    const Vec3 centre = car.chassis.position_m + car.chassis.orientation * p.body.mount_m[i] - Vec3(0, 0, s.grounded_length_m);
    const ClosestPoint cp = track.project(centre);
    w.contact_u_m = cp.u_m;
    w.contact_v_m = cp.v_m;
    w.contact_point_m = cp.point_m;
    w.contact_normal = cp.normal;
  }
  car.drivetrain.gear = 1;
  car.drivetrain.target_gear = 1;
  car.drivetrain.engine_rpm = p.drivetrain.idle_rpm;
  return car;
}

void apply_car_event(CarState& car, const PhysicsParams& p, InputEvent e, TickReport& report) {
  DrivetrainState& ds = car.drivetrain;
  switch (e) {
    case InputEvent::ShiftUp: begin_shift(ds, p.drivetrain, ds.gear + 1); break;
    case InputEvent::ShiftDown: begin_shift(ds, p.drivetrain, ds.gear - 1); break;
    case InputEvent::ToggleAutoGearbox: ds.auto_gearbox = !ds.auto_gearbox; break;
    case InputEvent::ResetCar: break;  // the world resets the car
  }
}

void step_car(CarState& car, const PhysicsParams& p, const Track& track, const InputValues& in,
              double dt, TickReport& report, PhysicsTimings* timings) {
  const int64_t t0 = timings ? now_ns() : 0;
  TickContext ctx{p, track, dt, {}, {}, {}, {}, {}, {}, 0, {}, 0};
  const double quarter = 0.25 * p.body.car_mass_kg;
  ctx.suspension_mass_eff_kg = quarter * p.body.wheel_mass_kg / (quarter + p.body.wheel_mass_kg);
  const double steer = in.steer * p.drivetrain.max_steer_angle_rad;
  ctx.steer_rad = {steer, steer, 0, 0};
  for (int i = 0; i < kWheelCount; ++i)
    ctx.steer_forward_body[i] = Vec3(std::cos(ctx.steer_rad[i]), std::sin(ctx.steer_rad[i]), 0);

  // Contact: closest surface point of each wheel centre, warm-started from the last tick.
  const Mat3 R = car.chassis.orientation.toRotationMatrix();
  const Vec3 axis = -R.col(2);
  for (int i = 0; i < kWheelCount; ++i) {
    WheelState& w = car.wheels[i];
    w.steer_angle_rad = ctx.steer_rad[i];
    const Vec3 centre = car.chassis.position_m + R * p.body.mount_m[i] + axis * w.suspension_length_m;
    ClosestPoint cp = track.closest_point(centre, w.contact_u_m, w.contact_v_m, kNewtonToleranceM, kNewtonMaxIterations);
    if (!cp.converged) {
      ++car.counters.newton_failures;
      report.events.push_back({SimEventKind::NewtonNotConverged, i, static_cast<double>(cp.iterations)});
    }
    car.counters.max_newton_iterations = std::max(car.counters.max_newton_iterations, cp.iterations);
    w.newton_iterations = cp.iterations;
    w.contact_u_m = cp.u_m;
    w.contact_v_m = cp.v_m;
    w.contact_point_m = cp.point_m;
    w.contact_normal = cp.normal;
    w.penetration_m = p.tyre.radius_m - cp.signed_distance_m;
    w.in_contact = w.penetration_m > 0;
    ctx.contact_point[i] = cp.point_m;
    ctx.contact_normal[i] = cp.normal;
  }
  find_blocker_candidates(car, p, track, ctx);
  prepare_body_contact(car, p, track, dt, ctx.body);
  update_drivetrain(car, p, in, dt, ctx, report);
  const int64_t t1 = timings ? now_ns() : 0;

  StateVec y;
  const ChassisState& c = car.chassis;
  put3(y, kPos, c.position_m);
  y[kQuat] = c.orientation.w(); y[kQuat + 1] = c.orientation.x(); y[kQuat + 2] = c.orientation.y(); y[kQuat + 3] = c.orientation.z();
  put3(y, kVel, c.velocity_m_per_s);
  put3(y, kAng, c.angular_velocity_rad_per_s);
  for (int i = 0; i < kWheelCount; ++i) {
    y[kLen + i] = car.wheels[i].suspension_length_m;
    y[kLenVel + i] = car.wheels[i].suspension_velocity_m_per_s;
    y[kSpin + i] = car.wheels[i].spin_rad_per_s;
  }

  Outputs out;
  StateVec k1, k2, k3, k4;
  derivative(y, ctx, k1, &out);
  derivative(y + (0.5 * dt) * k1, ctx, k2, nullptr);
  derivative(y + (0.5 * dt) * k2, ctx, k3, nullptr);
  derivative(y + dt * k3, ctx, k4, nullptr);
  const int64_t t2 = timings ? now_ns() : 0;
  y += (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);

  ChassisState& cs = car.chassis;
  cs.position_m = seg3(y, kPos);
  cs.orientation = Quat(y[kQuat], y[kQuat + 1], y[kQuat + 2], y[kQuat + 3]).normalized();
  cs.velocity_m_per_s = seg3(y, kVel);
  cs.angular_velocity_rad_per_s = seg3(y, kAng);
  bool clamp_hit = false;
  for (int i = 0; i < kWheelCount; ++i) {
    WheelState& w = car.wheels[i];
    w.suspension_length_m = y[kLen + i];
    w.suspension_velocity_m_per_s = y[kLenVel + i];
    w.spin_rad_per_s = y[kSpin + i];
    w.spin_angle_rad = std::fmod(w.spin_angle_rad + w.spin_rad_per_s * dt, 2 * kPi);
    if (w.spin_angle_rad < 0) w.spin_angle_rad += 2 * kPi;
    const WheelOutputs& o = out.wheels[i];
    if (o.sliding != w.sliding)
      report.events.push_back({o.sliding ? SimEventKind::GripLost : SimEventKind::GripRegained, i, o.slip_ratio});
    w.normal_force_n = o.normal_force_n;
    w.slip_ratio = o.slip_ratio;
    w.slip_angle_rad = o.slip_angle_rad;
    w.sliding = o.sliding;
    clamp_hit = clamp_hit || o.clamp_hit;
  }
  if (clamp_hit) {
    ++car.counters.damper_clamp_hits;
    report.events.push_back({SimEventKind::DamperClamp, -1, 0});
  }
  if (out.blocker_contact && !car.counters.blocker_contact) {
    ++car.counters.blocker_hits;
    report.events.push_back({SimEventKind::BlockerHit, -1, out.blocker_normal_speed_m_per_s});
  }
  car.counters.blocker_contact = out.blocker_contact;
  if (timings) {
    const int64_t t3 = now_ns();
    timings->contact_ns += t1 - t0;       // closest points, blocker candidates, drivetrain
    timings->forces_ns += t2 - t1;        // the four RK4 derivative evaluations
    timings->integration_ns += t3 - t2;   // RK4 combination and state write-back
  }
}

}  // namespace tunesim
