// Weight transfer against the rigid-car value, worked from first principles.
//
// Moments about the ground point under the centre of mass of the whole car (sprung mass M with its
// centre of mass at height h, four wheels of mass m_w with centres at height r) accelerating at a
// along x, no pitch acceleration: the tyre forces act at ground level (no moment), the weights of
// the front and rear wheels cancel (wheelbase centred), and the normal forces N at x = +-L/2 must
// balance the inertial moment a (M h + 4 m_w r):
//   (N_rear_axle - N_front_axle) L / 2 = a (M h + 4 m_w r)
// so per wheel (each axle has two):  N_rear_wheel - N_front_wheel = a (M h + 4 m_w r) / L.
// Cornering, the same about the x axis with the track width T:
//   N_outside_wheel - N_inside_wheel = a_y (M h + 4 m_w r) / T   (front and rear alike: same springs).
//
// The rigid value leaves out that the body pitches/rolls and moves its centre of mass by h theta,
// adding M g h theta; with theta = dN / (k_eff L) that is a fraction g M h / (k_eff L^2) (or T^2).
// The test tuning below makes it small with stiff springs: rest length 0.326 m, grounded 0.300 m,
//   k = M g / (4 (0.326 - 0.300)) = 1200 * 9.81 / 0.104 = 113,192 N/m,
// tyre contact stiffness k_t = 1e6 N/m in series: k_eff = 101,683 N/m. With h = 0.497 m (below):
//   pitch: 9.81 * 1200 * 0.497 / (101,683 * 2.6^2) = 0.85 %;  roll: / (101,683 * 1.6^2) = 2.2 %.
// Drag is set to 0 (it would act at the centre of mass and add its own moment).
//
// h by hand: tyre deflection (M/4 + m_w) g / k_t = 310 * 9.81 / 1e6 = 3.04 mm; the mount sits
// 0.15 m above the centre of mass, the wheel centre 0.300 m below the mount:
//   h = r - deflection + grounded - 0.15 = 0.35 - 0.00304 + 0.300 - 0.15 = 0.49696 m.
//   M h + 4 m_w r = 1200 * 0.49696 + 4 * 10 * 0.347 = 596.35 + 13.88 = 610.23 kg m.
//   per wheel and per m/s^2: longitudinal 610.23 / 2.6 = 234.7 N, lateral 610.23 / 1.6 = 381.4 N.
#include <cmath>

#include "physics_test_support.hpp"
#include "sim_server/physics/car_physics.hpp"

namespace tunesim {
namespace {

constexpr double kTransferPerAccelLongN = 610.23 / 2.6;  // N per m/s^2, per wheel (worked above)
constexpr double kTransferPerAccelLatN = 610.23 / 1.6;

DesignerParams stiff_designer() {
  DesignerParams d = default_designer_params();
  d.suspension.min_compression_ratio = 0;
  d.suspension.max_length_m = 0.326;
  d.tyre.contact_stiffness_n_per_m = 1e6;
  d.body.drag_coefficient_n_s2_per_m2 = 0;
  return d;
}

Vec3 body_axis(const CarState& c, int i) { return c.chassis.orientation.toRotationMatrix().col(i); }
double forward_speed(const CarState& c) { return c.chassis.velocity_m_per_s.dot(body_axis(c, 0)); }
double rear_minus_front_n(const CarState& c) {
  const auto& w = c.wheels;
  return 0.5 * ((w[2].normal_force_n + w[3].normal_force_n) - (w[0].normal_force_n + w[1].normal_force_n));
}
double left_minus_right_n(const CarState& c) {
  const auto& w = c.wheels;
  return 0.5 * ((w[0].normal_force_n + w[2].normal_force_n) - (w[1].normal_force_n + w[3].normal_force_n));
}

struct Window {
  double accel_m_per_s2 = 0;   // mean acceleration over the window (velocity change / time)
  double transfer_n = 0;       // mean per-wheel difference over the window
  double mean_pitch_nose_z = 0;  // mean z of the body x axis: > 0 nose up
};

// Runs inputs for run_s, averaging over [from_s, run_s).
Window measure(World& w, const Track& track, const InputValues& in, double from_s, double run_s) {
  TickInputs ti;
  ti.values = in;
  TickReport rep;
  const int from = static_cast<int>(from_s * 1000), to = static_cast<int>(run_s * 1000);
  Window out;
  double v0 = 0;
  for (int tick = 0; tick < to; ++tick) {
    step_world(w, track, ti, rep);
    if (tick == from) v0 = forward_speed(w.car);
    if (tick > from) {
      out.transfer_n += rear_minus_front_n(w.car);
      out.mean_pitch_nose_z += body_axis(w.car, 0).z();
    }
  }
  const int n = to - from - 1;
  out.transfer_n /= n;
  out.mean_pitch_nose_z /= n;
  out.accel_m_per_s2 = (forward_speed(w.car) - v0) / (n * 1e-3);
  return out;
}

TEST(WeightTransfer, LaunchMatchesTheRigidCarAtThreeThrottles) {
  const Track ground = testing::load_track("flat.toml");
  for (double throttle : {0.3, 0.55, 0.8}) {
    World w = make_world(ground, testing::solved(stiff_designer()));
    const Window m = measure(w, ground, {throttle, 0, 0, 0}, 0.6, 1.6);
    ASSERT_EQ(w.car.drivetrain.gear, 1) << "the window must not contain a shift";
    EXPECT_GT(m.accel_m_per_s2, 1.0) << throttle;
    const double expected = m.accel_m_per_s2 * kTransferPerAccelLongN;
    EXPECT_NEAR(m.transfer_n, expected, 0.05 * expected) << "throttle " << throttle << " a " << m.accel_m_per_s2;
    EXPECT_GT(m.mean_pitch_nose_z, 0) << "nose must rise under acceleration";
    RecordProperty("launch_" + std::to_string(throttle) + "_measured_over_expected", std::to_string(m.transfer_n / expected));
  }
}

TEST(WeightTransfer, BrakingMatchesTheRigidCarAtThreeBrakeLevels) {
  const Track ground = testing::load_track("flat.toml");
  for (double brake : {0.15, 0.3, 0.45}) {
    World w = make_world(ground, testing::solved(stiff_designer()));
    TickInputs ti;
    ti.values = {0.6, 0, 0, 0};
    TickReport rep;
    while (forward_speed(w.car) < 14.0) step_world(w, ground, ti, rep);
    ASSERT_EQ(w.car.drivetrain.gear, 1);
    const Window m = measure(w, ground, {0, brake, 0, 0}, 0.4, 1.2);
    ASSERT_GT(forward_speed(w.car), 1.0) << "the car stopped inside the window";
    EXPECT_LT(m.accel_m_per_s2, -1.0) << brake;
    const double expected = m.accel_m_per_s2 * kTransferPerAccelLongN;  // negative: front heavier
    EXPECT_NEAR(m.transfer_n, expected, 0.05 * std::abs(expected)) << "brake " << brake << " a " << m.accel_m_per_s2;
    EXPECT_LT(m.mean_pitch_nose_z, 0) << "nose must dive under braking";
    RecordProperty("braking_" + std::to_string(brake) + "_measured_over_expected", std::to_string(m.transfer_n / expected));
  }
}

// Steady left turn at constant steer, speed held by a throttle controller; the lateral
// acceleration is the centripetal one, yaw rate x velocity, along the body's y axis.
TEST(WeightTransfer, SteadyCorneringMatchesTheRigidCarAtThreeLateralAccelerations) {
  const Track ground = testing::load_track("flat.toml");
  for (double speed : {9.0, 12.5, 15.5}) {
    World w = make_world(ground, testing::solved(stiff_designer()));
    TickInputs ti;
    TickReport rep;
    double a_sum = 0, transfer_sum = 0, roll_sum = 0;
    int n = 0;
    for (int tick = 0; tick < 14000; ++tick) {
      const double v = forward_speed(w.car);
      ti.values = {std::clamp(0.3 + 0.5 * (speed - v), 0.0, 1.0), 0, 0.1, 0};
      step_world(w, ground, ti, rep);
      if (tick >= 12000) {
        const Vec3 a = w.car.chassis.angular_velocity_rad_per_s.cross(w.car.chassis.velocity_m_per_s);
        a_sum += a.dot(body_axis(w.car, 1));
        transfer_sum += left_minus_right_n(w.car);
        roll_sum += body_axis(w.car, 1).z();  // > 0: left side up, rolled towards the right (outside)
        ++n;
      }
    }
    ASSERT_EQ(w.car.drivetrain.gear, 1);
    const double a_y = a_sum / n, transfer = transfer_sum / n;
    EXPECT_GT(a_y, 1.0) << "speed " << speed;
    const double expected = -a_y * kTransferPerAccelLatN;  // turning left: the right (outside) wheels gain
    EXPECT_NEAR(transfer, expected, 0.05 * std::abs(expected)) << "speed " << speed << " a_y " << a_y;
    EXPECT_GT(roll_sum / n, 0) << "the body must roll towards the outside of the turn";
    RecordProperty("cornering_" + std::to_string(a_y) + "_measured_over_expected", std::to_string(transfer / expected));
  }
}

// The seed's video: while the gear shift cuts the drive, front and rear suspensions equalise.
TEST(WeightTransfer, ShiftCutHalvesTheFrontRearSuspensionDifference) {
  const Track ground = testing::load_track("flat.toml");
  World w = make_world(ground, testing::default_physics());
  TickInputs ti;
  ti.values = {1, 0, 0, 0};
  TickReport rep;
  auto front_minus_rear = [&] {
    const auto& wh = w.car.wheels;
    return 0.5 * ((wh[0].suspension_length_m + wh[1].suspension_length_m) -
                  (wh[2].suspension_length_m + wh[3].suspension_length_m));
  };
  double before = 0;
  int tick = 0;
  for (; tick < 20000 && w.car.drivetrain.shift_timer_s == 0; ++tick) {
    before = front_minus_rear();
    step_world(w, ground, ti, rep);
  }
  ASSERT_GT(w.car.drivetrain.shift_timer_s, 0) << "no shift within 20 s";
  EXPECT_GT(before, 0.02) << "under acceleration the front must extend and the rear compress";
  double smallest = std::abs(front_minus_rear());
  while (w.car.drivetrain.shift_timer_s > 0) {
    step_world(w, ground, ti, rep);
    smallest = std::min(smallest, std::abs(front_minus_rear()));
  }
  EXPECT_LT(smallest, 0.5 * before) << "before the cut " << before << " m, smallest during it " << smallest << " m";
}

}  // namespace
}  // namespace tunesim
