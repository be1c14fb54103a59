// The solver's formulas, checked against values worked by hand from the seed's equations.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "sim_server/tuning/parameter_table.hpp"
#include "sim_server/tuning/solver.hpp"
#include "test_helpers.hpp"

namespace tunesim {
namespace {

constexpr double kG = 9.81;
constexpr double kTol = 1e-9;

// What the solver must give, worked by hand from the seed's equations (the working is beside
// each tuning below). Clamped dampers: min(requested, m / dt), m_eff for the suspension and the
// wheel mass for the tyre contact.
struct Expected {
  double rest_m, k_n_per_m, kc_n_per_m;                // rest length, spring, compressed spring
  double c_n_s_per_m, cc_n_s_per_m, ct_n_s_per_m;      // requested dampers
  double c_in_force, cc_in_force, ct_in_force;         // after the clamp
  double m_eff_kg, spin_inertia_kg_m2;
  double inertia_x, inertia_y, inertia_z;              // kg m^2
  double half_x_m, half_y_m, half_z_m, steer_rad;
};

void expect_solved(const DesignerParams& d, double dt, const Expected& e) {
  const SolveResult r = solve(d, dt, false);
  ASSERT_TRUE(r.ok) << (r.errors.empty() ? "" : r.errors[0].message);
  const auto& p = r.physics;
  EXPECT_NEAR(p.suspension.rest_length_m, e.rest_m, kTol);
  EXPECT_NEAR(p.suspension.elasticity_n_per_m, e.k_n_per_m, kTol * e.k_n_per_m);
  EXPECT_NEAR(p.suspension.compressed_elasticity_n_per_m, e.kc_n_per_m, kTol * e.kc_n_per_m);
  EXPECT_NEAR(r.derived.requested_damper_n_s_per_m, e.c_n_s_per_m, kTol * e.c_n_s_per_m);
  EXPECT_NEAR(r.derived.requested_compressed_damper_n_s_per_m, e.cc_n_s_per_m, kTol * e.cc_n_s_per_m);
  EXPECT_NEAR(r.derived.requested_contact_damper_n_s_per_m, e.ct_n_s_per_m, kTol * e.ct_n_s_per_m);
  EXPECT_NEAR(p.suspension.damper_n_s_per_m, e.c_in_force, kTol * e.c_in_force);
  EXPECT_NEAR(p.suspension.compressed_damper_n_s_per_m, e.cc_in_force, kTol * e.cc_in_force);
  EXPECT_NEAR(p.tyre.contact_damper_n_s_per_m, e.ct_in_force, kTol * e.ct_in_force + kTol);
  EXPECT_NEAR(r.derived.suspension_reduced_mass_kg, e.m_eff_kg, kTol);
  // Static equilibrium: the spring carries a quarter of the car at the grounded length.
  EXPECT_NEAR(p.suspension.elasticity_n_per_m * (p.suspension.rest_length_m - p.suspension.grounded_length_m),
              d.body.car_mass_kg * kG / 4, 1e-6);
  EXPECT_NEAR(p.tyre.spin_inertia_kg_m2, e.spin_inertia_kg_m2, kTol);
  const double M = d.body.car_mass_kg;
  EXPECT_NEAR(p.body.inertia_kg_m2.x(), e.inertia_x, 1e-9 * M);
  EXPECT_NEAR(p.body.inertia_kg_m2.y(), e.inertia_y, 1e-9 * M);
  EXPECT_NEAR(p.body.inertia_kg_m2.z(), e.inertia_z, 1e-9 * M);
  EXPECT_DOUBLE_EQ(p.body.half_extents_m.x(), e.half_x_m);
  EXPECT_DOUBLE_EQ(p.body.half_extents_m.y(), e.half_y_m);
  EXPECT_DOUBLE_EQ(p.body.half_extents_m.z(), e.half_z_m);
  EXPECT_DOUBLE_EQ(p.drivetrain.max_steer_angle_rad, e.steer_rad);
  EXPECT_DOUBLE_EQ(p.gravity_m_per_s2, kG);
  EXPECT_DOUBLE_EQ(p.tick_dt_s, dt);
}

// The defaults (parameter table): M = 1200 kg, m_w = 10 kg; max length 0.40 m, min compression
// ratio 0.2, grounded 0.30 m; damping 0.5, compressed damping 0.8; 5 m/s into 0.05 m; contact
// 200,000 N/m with factor 0.3; radius 0.35 m; body 4.2 x 1.8 x 0.7 m; steer 35 deg; dt 1 ms.
//   rest = 0.40 / (1 - 0.2) = 0.5 m
//   k    = M g / (4 (rest - grounded)) = 1200 * 9.81 / (4 * 0.2) = 11,772 / 0.8 = 14,715 N/m
//   kc   = m_w v^2 / p^2 = 10 * 25 / 0.0025 = 100,000 N/m
//   c    = 0.5 * 2 sqrt(k M / 4) = sqrt(14,715 * 300) = sqrt(4,414,500) = 2,101.0712 N s/m
//          (2,101^2 = 4,414,201; the 299 left over adds 299 / 4,202 = 0.0712)
//   cc   = 0.8 * 2 sqrt(kc M / 4) = 1.6 sqrt(3e7) = 1.6 * 5,477.2256 = 8,763.5609 N s/m
//   ct   = 0.3 * 2 sqrt(200,000 * 10) = 0.6 sqrt(2e6) = 0.6 * 1,414.2136 = 848.5281 N s/m
//   m_eff = (M/4) m_w / (M/4 + m_w) = 3,000 / 310 = 9.6774 kg; m_eff / dt = 9,677.42 N s/m,
//          above c and cc (no clamp); m_w / dt = 10,000 N s/m above ct
//   spin  = m_w r^2 / 2 = 10 * 0.1225 / 2 = 0.6125 kg m^2
//   I     = M/12 (b^2 + c^2) = 100 * (1.8^2 + 0.7^2, 4.2^2 + 0.7^2, 4.2^2 + 1.8^2)
//         = 100 * (3.73, 18.13, 20.88) = 373, 1813, 2088 kg m^2
//   steer = 35 pi / 180 = 0.610865238 rad
TEST(TuningFormulas, DefaultTuningMatchesHandWorkedValues) {
  expect_solved(default_designer_params(), 0.001,
                {0.5, 14715.0, 1e5, 2101.071155387175, 8763.560920082658, 848.5281374238571, 2101.071155387175,
                 8763.560920082658, 848.5281374238571, 3000.0 / 310.0, 0.6125, 373.0, 1813.0, 2088.0, 2.1, 0.9, 0.35,
                 0.6108652381980153});
}

// The variant (test_helpers.hpp): M = 1500 kg, m_w = 15 kg; max length 0.45 m, ratio 0.25,
// grounded 0.33 m; damping 0.6, compressed 0.7; 6 m/s into 0.04 m; contact 250,000 N/m with
// factor 0.4; radius 0.33 m; body 4.5 x 1.9 x 0.9 m; steer 30 deg.
//   rest = 0.45 / 0.75 = 0.6 m
//   k    = 1500 * 9.81 / (4 * 0.27) = 14,715 / 1.08 = 13,625 N/m
//   kc   = 15 * 36 / 0.0016 = 337,500 N/m
//   c    = 0.6 * 2 sqrt(13,625 * 375) = 1.2 sqrt(5,109,375) = 1.2 * 2,260.3927 = 2,712.4712 N s/m
//   cc   = 0.7 * 2 sqrt(337,500 * 375) = 1.4 sqrt(126,562,500) = 1.4 * 11,250 = 15,750 N s/m
//   ct   = 0.4 * 2 sqrt(250,000 * 15) = 0.8 sqrt(3,750,000) = 0.8 * 1,936.4917 = 1,549.1933 N s/m
//   m_eff = 375 * 15 / 390 = 14.4231 kg; at dt = 1 ms m_eff / dt = 14,423.08 N s/m: cc is clamped
//          to it, c is not; m_w / dt = 15,000 > ct. At dt = 2 ms: 7,211.54 (cc clamped), 7,500 > ct.
//   spin  = 15 * 0.33^2 / 2 = 15 * 0.1089 / 2 = 0.81675 kg m^2
//   I     = 125 * (3.61 + 0.81, 20.25 + 0.81, 20.25 + 3.61) = 552.5, 2632.5, 2982.5 kg m^2
//   steer = 30 pi / 180 = pi / 6 = 0.523598776 rad
constexpr double kVariantMeff = 375.0 * 15.0 / 390.0;

TEST(TuningFormulas, VariantTuningMatchesHandWorkedValues) {
  expect_solved(test::variant_params(), 0.001,
                {0.6, 13625.0, 337500.0, 2712.471198003768, 15750.0, 1549.193338482967, 2712.471198003768,
                 kVariantMeff / 0.001, 1549.193338482967, kVariantMeff, 0.81675, 552.5, 2632.5, 2982.5, 2.25, 0.95,
                 0.45, 0.5235987755982988});
}

TEST(TuningFormulas, OtherTickDtMatchesHandWorkedValues) {
  expect_solved(test::variant_params(), 0.002,
                {0.6, 13625.0, 337500.0, 2712.471198003768, 15750.0, 1549.193338482967, 2712.471198003768,
                 kVariantMeff / 0.002, 1549.193338482967, kVariantMeff, 0.81675, 552.5, 2632.5, 2982.5, 2.25, 0.95,
                 0.45, 0.5235987755982988});
}

TEST(TuningFormulas, DefaultsAreTheDocumentedOnes) {
  const DesignerParams d = default_designer_params();
  const SolveResult r = solve(d);
  ASSERT_TRUE(r.ok);
  // rest = 0.4 / 0.8 = 0.5 m; k = 1200 * 9.81 / (4 * 0.2) = 14715 N/m; kc = 10 * 25 / 0.0025 = 1e5 N/m.
  EXPECT_NEAR(r.physics.suspension.rest_length_m, 0.5, 1e-12);
  EXPECT_NEAR(r.physics.suspension.elasticity_n_per_m, 14715.0, 1e-9);
  EXPECT_NEAR(r.physics.suspension.compressed_elasticity_n_per_m, 1e5, 1e-6);
  EXPECT_NEAR(r.physics.suspension.damper_n_s_per_m, 2101.071155387175, 1e-9);  // sqrt(14,715 * 300), above
  EXPECT_EQ(r.physics.drivetrain.gear_count, 5);
  EXPECT_EQ(r.physics.drivetrain.torque_point_count, 7);
  EXPECT_DOUBLE_EQ(r.physics.drivetrain.torque_curve_nm[3], 320.0);
  ASSERT_EQ(r.clamps.size(), 4u);
  for (int i = 0; i < 3; ++i) EXPECT_FALSE(r.clamps[i].binds) << r.clamps[i].parameter;
  // Outside the travel the physics sums both dampers: 2101 + 8764 N s/m > m_eff / dt = 9677 N s/m.
  const DamperClamp& outside = r.clamps[3];
  EXPECT_EQ(outside.parameter, "suspension.outside_travel_damper_n_s_per_m");
  EXPECT_DOUBLE_EQ(outside.requested_n_s_per_m,
                   r.physics.suspension.damper_n_s_per_m + r.physics.suspension.compressed_damper_n_s_per_m);
  EXPECT_TRUE(outside.binds);
  EXPECT_NEAR(outside.effective_n_s_per_m, (300.0 * 10.0 / 310.0) / 0.001, 1e-9);
}

TEST(TuningFormulas, MountsAreSymmetricAboutTheCentreOfMass) {
  const DesignerParams d = test::variant_params();
  const SolveResult r = solve(d);
  ASSERT_TRUE(r.ok);
  const auto& m = r.physics.body.mount_m;
  const double x = d.body.wheelbase_m / 2, y = d.body.track_width_m / 2, z = d.body.mount_height_above_com_m;
  EXPECT_EQ(m[0], Vec3(x, y, z));    // front-left
  EXPECT_EQ(m[1], Vec3(x, -y, z));   // front-right
  EXPECT_EQ(m[2], Vec3(-x, y, z));   // rear-left
  EXPECT_EQ(m[3], Vec3(-x, -y, z));  // rear-right
  Vec3 sum = m[0] + m[1] + m[2] + m[3];
  EXPECT_NEAR(sum.x(), 0, 1e-15);
  EXPECT_NEAR(sum.y(), 0, 1e-15);
}

TEST(TuningFormulas, EveryPhysicsFieldComesFromTheDesigner) {
  const DesignerParams d = test::variant_params();
  const SolveResult r = solve(d);
  ASSERT_TRUE(r.ok);
  const auto& p = r.physics;
  EXPECT_EQ(p.body.car_mass_kg, d.body.car_mass_kg);
  EXPECT_EQ(p.body.wheel_mass_kg, d.body.wheel_mass_kg);
  EXPECT_EQ(p.body.drag_coefficient_n_s2_per_m2, d.body.drag_coefficient_n_s2_per_m2);
  EXPECT_EQ(p.suspension.min_length_m, d.suspension.min_length_m);
  EXPECT_EQ(p.suspension.max_length_m, d.suspension.max_length_m);
  EXPECT_EQ(p.suspension.grounded_length_m, d.suspension.grounded_length_m);
  EXPECT_EQ(p.tyre.radius_m, d.tyre.radius_m);
  EXPECT_EQ(p.tyre.contact_stiffness_n_per_m, d.tyre.contact_stiffness_n_per_m);
  EXPECT_EQ(p.tyre.friction_coefficient, d.tyre.friction_coefficient);
  EXPECT_EQ(p.tyre.longitudinal_stiffness_n, d.tyre.longitudinal_stiffness_n);
  EXPECT_EQ(p.tyre.cornering_stiffness_n_per_rad, d.tyre.cornering_stiffness_n_per_rad);
  EXPECT_EQ(p.tyre.low_speed_m_per_s, d.tyre.low_speed_m_per_s);
  const auto& dd = d.drivetrain;
  const auto& pd = p.drivetrain;
  ASSERT_EQ(pd.torque_point_count, static_cast<int>(dd.torque_curve_rpm.size()));
  for (int i = 0; i < kMaxTorquePoints; ++i) {
    EXPECT_EQ(pd.torque_curve_rpm[i], i < pd.torque_point_count ? dd.torque_curve_rpm[i] : 0.0);
    EXPECT_EQ(pd.torque_curve_nm[i], i < pd.torque_point_count ? dd.torque_curve_nm[i] : 0.0);
  }
  ASSERT_EQ(pd.gear_count, static_cast<int>(dd.gear_ratios.size()));
  for (int i = 0; i < kMaxGears; ++i) EXPECT_EQ(pd.gear_ratios[i], i < pd.gear_count ? dd.gear_ratios[i] : 0.0);
  EXPECT_EQ(pd.reverse_ratio, dd.reverse_ratio);
  EXPECT_EQ(pd.final_drive_ratio, dd.final_drive_ratio);
  EXPECT_EQ(pd.idle_rpm, dd.idle_rpm);
  EXPECT_EQ(pd.redline_rpm, dd.redline_rpm);
  EXPECT_EQ(pd.shift_up_rpm, dd.shift_up_rpm);
  EXPECT_EQ(pd.shift_down_rpm, dd.shift_down_rpm);
  EXPECT_EQ(pd.shift_delay_s, dd.shift_delay_s);
  EXPECT_EQ(pd.brake_torque_front_nm, dd.brake_torque_front_nm);
  EXPECT_EQ(pd.brake_torque_rear_nm, dd.brake_torque_rear_nm);
  EXPECT_EQ(pd.handbrake_torque_nm, dd.handbrake_torque_nm);
  EXPECT_EQ(pd.drivetrain_efficiency, dd.drivetrain_efficiency);
}

TEST(TuningFormulas, SolveIsAPureFunction) {
  const DesignerParams d = test::variant_params();
  PhysicsParams a = solve(d).physics;
  PhysicsParams b = solve(d).physics;
  std::vector<double> va, vb;
  for_each_field(a, [&](const std::string&, auto& v) { va.push_back(static_cast<double>(v)); });
  for_each_field(b, [&](const std::string&, auto& v) { vb.push_back(static_cast<double>(v)); });
  ASSERT_EQ(va.size(), vb.size());
  for (size_t i = 0; i < va.size(); ++i) {
    EXPECT_TRUE(std::isfinite(va[i])) << i;
    EXPECT_EQ(std::memcmp(&va[i], &vb[i], sizeof(double)), 0) << i;
  }
}

TEST(TuningFormulas, DefaultsComeFromTheParameterTable) {
  const DesignerParams d = default_designer_params();
  for (const auto& info : parameter_table()) {
    if (info.kind == ParameterKind::kScalar) {
      EXPECT_EQ(info.get(d), info.default_value) << info.key();
      EXPECT_TRUE(info.in_range(info.default_value)) << info.key();
    } else {
      EXPECT_EQ(info.get_array(d), info.default_values) << info.key();
    }
  }
  EXPECT_EQ(d.suspension.grounded_length_m, 0.30);
  EXPECT_EQ(d.body.car_mass_kg, 1200);
}

}  // namespace
}  // namespace tunesim
