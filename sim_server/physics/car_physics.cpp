#include "sim_server/physics/car_physics.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include "sim_server/core/det_math.hpp"

#include "sim_server/physics/blockers.hpp"
#include "sim_server/physics/body_contact.hpp"
#include "sim_server/physics/clamp_limits.hpp"
#include "sim_server/physics/suspension.hpp"
#include "sim_server/physics/tyre.hpp"

namespace tunesim {
namespace {

// RK4 state: position(3) quaternion wxyz(4) velocity(3) angular velocity(3), then per wheel
// L(4) L'(4) spin(4) tread deflection x(4) and y(4) brake wind-up(4).
constexpr int kDim = 37;
constexpr int kPos = 0, kQuat = 3, kVel = 7, kAng = 10, kLen = 13, kLenVel = 17, kSpin = 21;
constexpr int kTreadX = 25, kTreadY = 29, kBrake = 33;
using StateVec = Eigen::Matrix<double, kDim, 1>;

// Everything frozen for the duration of one tick.
struct TickContext {
  TickContext(const PhysicsParams& params, const Track& t, double dt_s) : p(params), track(t), dt(dt_s) {}
  const PhysicsParams& p;
  const Track& track;
  double dt;
  std::array<Vec3, kWheelCount> contact_point{};
  std::array<Vec3, kWheelCount> contact_normal{};
  std::array<Vec3, kWheelCount> steer_forward_body{};  // (cos, sin, 0) of the steer angle
  std::array<Vec3, kWheelCount> axle_body{};           // (-sin, cos, 0): the spin axis, to the left
  WheelTorques torques;
  double suspension_damper_limit = 0;
  ClampCheck contact_damper;
  TreadCoefficients tread;
  BrakeCoefficients brake;
  BlockerCandidates blockers;
  BodyContactFrame body;  // body points' contact planes for this tick
};

// Per-wheel outputs of a derivative evaluation, kept from the first RK4 stage for the state.
struct WheelOutputs {
  double normal_force_n = 0, slip_ratio = 0, slip_angle_rad = 0;
  double requested_damper_n_s_per_m = 0;
  bool sliding = false, in_contact = false, damper_clamped = false, outside_travel = false;
};
struct Outputs {
  std::array<WheelOutputs, kWheelCount> wheels;
  BlockerContact blocker;
};

int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch()).count();
}

Vec3 seg3(const StateVec& y, int i) { return Vec3(y[i], y[i + 1], y[i + 2]); }
void put3(StateVec& y, int i, const Vec3& v) { y[i] = v.x(); y[i + 1] = v.y(); y[i + 2] = v.z(); }

// dy/dt of the RK4 state (equations in car_physics.hpp).
void derivative(const StateVec& y, const TickContext& ctx, StateVec& dy, Outputs* out) {
  const PhysicsParams& p = ctx.p;
  const BodyParams& body = p.body;
  const TyreParams& t = p.tyre;
  const double m_w = body.wheel_mass_kg;
  const double r = t.radius_m;
  const Vec3 g(0, 0, -p.gravity_m_per_s2);

  const Vec3 pos = seg3(y, kPos);
  const Quat q(y[kQuat], y[kQuat + 1], y[kQuat + 2], y[kQuat + 3]);
  const Vec3 v = seg3(y, kVel);
  const Vec3 w = seg3(y, kAng);
  const Mat3 R = q.normalized().toRotationMatrix();
  const Vec3 axis = -R.col(2);  // suspension axis, pointing from mount to wheel

  std::array<Vec3, kWheelCount> wheel_force, wheel_torque, r_mount, r_centre;
  std::array<double, kWheelCount> axial_force, susp_force;
  for (int i = 0; i < kWheelCount; ++i) {
    const double L = y[kLen + i], Ld = y[kLenVel + i], spin = y[kSpin + i];
    r_mount[i] = R * body.mount_m[i];
    r_centre[i] = r_mount[i] + axis * L;
    const Vec3 e_axle = R * ctx.axle_body[i];

    const SuspensionForce sf = suspension_force(p.suspension, ctx.suspension_damper_limit, L, Ld);

    // Tyre against the contact plane found at the start of the tick, acting at the patch.
    Vec3 ft(0, 0, 0), couple(0, 0, 0);
    double ex_rate = 0, ey_rate = 0;
    const Vec3& n = ctx.contact_normal[i];
    const double dist = (pos + r_centre[i] - ctx.contact_point[i]).dot(n);
    const double pen = r - dist;
    if (pen > 0) {
      const Vec3 r_patch = r_centre[i] - r * n;
      const Vec3 v_patch = v + w.cross(r_patch) + axis * Ld;
      const double normal = tyre_normal_force_n(t, ctx.contact_damper.effective, pen, v_patch.dot(n));
      const Vec3 fwd_world = R * ctx.steer_forward_body[i];
      Vec3 f = fwd_world - n * fwd_world.dot(n);
      f.normalize();
      const Vec3 side = n.cross(f);
      const double vx = v_patch.dot(f), vy = v_patch.dot(side);
      const double ux = vx - spin * r;
      const TreadForce tf = tread_force(ctx.tread, normal, vx, ux, vy, y[kTreadX + i], y[kTreadY + i]);
      ex_rate = tf.ex_rate;
      ey_rate = tf.ey_rate;
      ft = normal * n + tf.fx_n * f + tf.fy_n * side;
      couple = (-r * n).cross(ft);
      if (out) {
        WheelOutputs& o = out->wheels[i];
        const double denom = std::max(std::abs(vx), t.low_speed_m_per_s);
        o.normal_force_n = normal;
        o.slip_ratio = -ux / denom;
        o.slip_angle_rad = det::atan2(vy, std::max(std::abs(vx), 1e-3));
        o.sliding = tf.sliding;
        o.in_contact = true;
      }
    }
    if (out) {
      out->wheels[i].damper_clamped = sf.clamped;
      out->wheels[i].outside_travel = sf.outside_travel;
      out->wheels[i].requested_damper_n_s_per_m = sf.requested_damper_n_s_per_m;
    }

    // Spin about the axle: drive, brake and the tyre couple's axle component.
    const double t_drive = ctx.torques.drive_nm[i];
    const double t_brake = brake_torque_nm(ctx.brake, ctx.torques.brake_max_nm[i], y[kBrake + i], spin);
    const double couple_axle = couple.dot(e_axle);
    dy[kSpin + i] = (t_drive + t_brake + couple_axle) / t.spin_inertia_kg_m2;
    dy[kTreadX + i] = ex_rate;
    dy[kTreadY + i] = ey_rate;
    dy[kBrake + i] = spin;

    // What the chassis feels from this corner.
    const Vec3 f_ext = ft + m_w * g;
    axial_force[i] = f_ext.dot(axis);
    susp_force[i] = sf.force_n;
    const Vec3 f_perp = f_ext - axial_force[i] * axis;
    const Vec3 f_mount = -sf.force_n * axis;
    wheel_force[i] = f_mount + f_perp;
    wheel_torque[i] = r_mount[i].cross(f_mount) + r_centre[i].cross(f_perp) + (couple - couple_axle * e_axle) -
                      (t_drive + t_brake) * e_axle;
  }

  // Pairwise sums keep the left/right mirror exact in floating point.
  Vec3 force = (wheel_force[0] + wheel_force[1]) + (wheel_force[2] + wheel_force[3]);
  Vec3 torque = (wheel_torque[0] + wheel_torque[1]) + (wheel_torque[2] + wheel_torque[3]);
  force += body.car_mass_kg * g - body.drag_coefficient_n_s2_per_m2 * v.norm() * v;
  if (ctx.blockers.count > 0)
    blocker_forces(ctx.blockers, ctx.track, body, pos, R, v, w, force, torque, out ? &out->blocker : nullptr);
  body_ground_forces(ctx.body, pos, R, v, w, force, torque);

  // Along the axis only the chassis moves; perpendicular to it the wheels ride along.
  const double force_axial = force.dot(axis);
  const Vec3 acc_perp = (force - force_axial * axis) / (body.car_mass_kg + kWheelCount * m_w);
  const Vec3 acc = (force_axial / body.car_mass_kg) * axis + acc_perp;
  // The wheels' inertial force -m_w acc_perp acts at their centres, not at the centre of mass.
  const Vec3 centre_sum = (r_centre[0] + r_centre[1]) + (r_centre[2] + r_centre[3]);
  torque += centre_sum.cross(-m_w * acc_perp);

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
  }
}

void count_clamp(CarCounters& c, ClampName name, double requested, double allowed) {
  ClampCounter& k = c.clamps[static_cast<int>(name)];
  ++k.ticks;
  k.requested = requested;
  k.allowed = allowed;
}

}  // namespace

CarState car_at_rest(const PhysicsParams& p, const Track& track, const Vec3& ground_point_m, double heading_rad) {
  CarState car;
  const SuspensionParams& s = p.suspension;
  const BodyParams& b = p.body;
  const ClosestPoint ground = track.project(ground_point_m);
  const Vec3 n = ground.normal;
  // Body frame: z along the surface normal, x the heading projected into the surface.
  const Vec3 heading(det::cos(heading_rad), det::sin(heading_rad), 0);
  const Vec3 x_axis = (heading - n * heading.dot(n)).normalized();
  Mat3 frame;
  frame.col(0) = x_axis;
  frame.col(1) = n.cross(x_axis);
  frame.col(2) = n;
  car.chassis.orientation = Quat(frame).normalized();
  // Static loads along the normal: the spring carries the quarter car, the tyre also the wheel.
  const double g_normal = p.gravity_m_per_s2 * n.z();
  const double corner_mass_kg = 0.25 * b.car_mass_kg + b.wheel_mass_kg;
  const double spring_load = 0.25 * b.car_mass_kg * g_normal;
  const double length = static_suspension_length_m(s, spring_load);
  const double wheel_load = corner_mass_kg * g_normal;
  const double deflection = wheel_load / p.tyre.contact_stiffness_n_per_m;
  const double mount_height = p.tyre.radius_m - deflection + length;
  car.chassis.position_m = ground.point_m + n * (mount_height - b.mount_m[0].z());
  // The tread carries the weight's component along the surface, shared by the four wheels; the
  // lateral share is stored in the tread so the car does not settle sideways (the longitudinal
  // one needs a brake and is left to the brake's wind-up).
  const TreadCoefficients tread = tread_coefficients(p, p.tick_dt_s);
  const Vec3 g(0, 0, -p.gravity_m_per_s2);
  const Vec3 g_tangent = g - n * g.dot(n);
  const double lateral_force = -corner_mass_kg * g_tangent.dot(frame.col(1));
  for (int i = 0; i < kWheelCount; ++i) {
    WheelState& w = car.wheels[i];
    w.suspension_length_m = length;
    const Vec3 centre = car.chassis.position_m + car.chassis.orientation * b.mount_m[i] - n * length;
    const ClosestPoint cp = track.project(centre);
    w.contact_u_m = cp.u_m;
    w.contact_v_m = cp.v_m;
    w.contact_point_m = cp.point_m;
    w.contact_normal = cp.normal;
    double ex = 0, ey = 0;
    tread_deflection_for_force(tread, wheel_load, 0.0, lateral_force, ex, ey);
    w.tread_deflection_y_m = ey;
  }
  car.drivetrain.gear = 1;
  car.drivetrain.target_gear = 1;
  car.drivetrain.engine_rpm = p.drivetrain.idle_rpm;
  return car;
}

void apply_car_event(CarState& car, const PhysicsParams& p, InputEvent e, TickReport& report) {
  (void)report;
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
  TickContext ctx{p, track, dt};
  ctx.suspension_damper_limit = damper_limit_n_s_per_m(suspension_effective_mass_kg(p.body), dt);
  ctx.contact_damper = check_damper(p.tyre.contact_damper_n_s_per_m, p.body.wheel_mass_kg, dt);
  ctx.tread = tread_coefficients(p, dt);
  ctx.brake = brake_coefficients(p.tyre, dt);
  const double steer = in.steer * p.drivetrain.max_steer_angle_rad;
  const std::array<double, kWheelCount> steer_rad = {steer, steer, 0, 0};
  // Front wheels share the steer angle; the rear ones are straight (cos 0 = 1, sin 0 = 0 exactly).
  const double steer_cos = det::cos(steer), steer_sin = det::sin(steer);
  for (int i = 0; i < kWheelCount; ++i) {
    const double c = i < 2 ? steer_cos : 1.0, s = i < 2 ? steer_sin : 0.0;
    ctx.steer_forward_body[i] = Vec3(c, s, 0);
    ctx.axle_body[i] = Vec3(-s, c, 0);
  }

  // Contact: closest surface point of each wheel centre, warm-started from the last tick.
  const Mat3 R = car.chassis.orientation.toRotationMatrix();
  const Vec3 axis = -R.col(2);
  for (int i = 0; i < kWheelCount; ++i) {
    WheelState& w = car.wheels[i];
    w.steer_angle_rad = steer_rad[i];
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
  ctx.blockers = find_blocker_candidates(car.chassis, p.body, track);
  prepare_body_contact(car, p, track, dt, ctx.body);
  ctx.torques = update_drivetrain(car, p, in, dt, report);
  const int64_t t1 = timings ? now_ns() : 0;

  StateVec y;
  const ChassisState& c = car.chassis;
  put3(y, kPos, c.position_m);
  y[kQuat] = c.orientation.w(); y[kQuat + 1] = c.orientation.x(); y[kQuat + 2] = c.orientation.y(); y[kQuat + 3] = c.orientation.z();
  put3(y, kVel, c.velocity_m_per_s);
  put3(y, kAng, c.angular_velocity_rad_per_s);
  for (int i = 0; i < kWheelCount; ++i) {
    const WheelState& w = car.wheels[i];
    y[kLen + i] = w.suspension_length_m;
    y[kLenVel + i] = w.suspension_velocity_m_per_s;
    y[kSpin + i] = w.spin_rad_per_s;
    y[kTreadX + i] = w.tread_deflection_x_m;
    y[kTreadY + i] = w.tread_deflection_y_m;
    y[kBrake + i] = w.brake_wind_up_rad;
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
  bool damper_clamped = false, any_contact = false;
  double damper_requested = 0, damper_allowed = 0, suspension_requested = 0, compressed_requested = 0;
  for (int i = 0; i < kWheelCount; ++i) {
    WheelState& w = car.wheels[i];
    const WheelOutputs& o = out.wheels[i];
    w.suspension_length_m = y[kLen + i];
    w.suspension_velocity_m_per_s = y[kLenVel + i];
    w.spin_rad_per_s = y[kSpin + i];
    w.spin_angle_rad = std::fmod(w.spin_angle_rad + w.spin_rad_per_s * dt, 2 * kPi);
    if (w.spin_angle_rad < 0) w.spin_angle_rad += 2 * kPi;
    // Static friction anchors slip where the friction circle or the brake's limit is exceeded.
    w.tread_deflection_x_m = y[kTreadX + i];
    w.tread_deflection_y_m = y[kTreadY + i];
    release_tread(ctx.tread, o.normal_force_n, w.tread_deflection_x_m, w.tread_deflection_y_m);
    w.brake_wind_up_rad = y[kBrake + i];
    release_brake(ctx.brake, ctx.torques.brake_max_nm[i], w.brake_wind_up_rad);
    if (o.sliding != w.sliding)
      report.events.push_back({o.sliding ? SimEventKind::GripLost : SimEventKind::GripRegained, i, o.slip_ratio});
    w.normal_force_n = o.normal_force_n;
    w.slip_ratio = o.slip_ratio;
    w.slip_angle_rad = o.slip_angle_rad;
    w.sliding = o.sliding;
    any_contact = any_contact || o.in_contact;
    if (o.damper_clamped) {
      damper_clamped = true;
      damper_requested = std::max(damper_requested, o.requested_damper_n_s_per_m);
      damper_allowed = ctx.suspension_damper_limit;
      double& worst = o.outside_travel ? compressed_requested : suspension_requested;
      worst = std::max(worst, o.requested_damper_n_s_per_m);
    }
  }
  if (suspension_requested > 0)
    count_clamp(car.counters, ClampName::SuspensionDamper, suspension_requested, ctx.suspension_damper_limit);
  if (compressed_requested > 0)
    count_clamp(car.counters, ClampName::CompressedDamper, compressed_requested, ctx.suspension_damper_limit);
  if (any_contact && ctx.contact_damper.binds) {
    damper_clamped = true;
    damper_requested = std::max(damper_requested, ctx.contact_damper.requested);
    damper_allowed = ctx.contact_damper.allowed;
    count_clamp(car.counters, ClampName::TyreContactDamper, ctx.contact_damper.requested, ctx.contact_damper.allowed);
  }
  if (any_contact && ctx.tread.damper_x.binds)
    count_clamp(car.counters, ClampName::TyreLongitudinalSlope, ctx.tread.damper_x.requested, ctx.tread.damper_x.allowed);
  if (any_contact && ctx.tread.damper_y.binds)
    count_clamp(car.counters, ClampName::TyreLateralSlope, ctx.tread.damper_y.requested, ctx.tread.damper_y.allowed);
  if (damper_clamped) {
    ++car.counters.damper_clamp_hits;
    report.events.push_back({SimEventKind::DamperClamp, -1, damper_requested / damper_allowed});
  }
  if (out.blocker.contact && !car.counters.blocker_contact) {
    ++car.counters.blocker_hits;
    report.events.push_back({SimEventKind::BlockerHit, -1, out.blocker.normal_speed_m_per_s});
  }
  car.counters.blocker_contact = out.blocker.contact;
  if (timings) {
    const int64_t t3 = now_ns();
    timings->contact_ns += t1 - t0;       // closest points, blocker candidates, drivetrain
    timings->forces_ns += t2 - t1;        // the four RK4 derivative evaluations
    timings->integration_ns += t3 - t2;   // RK4 combination, state write-back, anchor release
  }
}

}  // namespace tunesim
