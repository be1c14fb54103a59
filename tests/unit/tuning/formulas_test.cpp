// The solver's formulas, checked against the seed's equations written out independently here.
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

void expect_seed_formulas(const DesignerParams& d, double dt) {
  const SolveResult r = solve(d, dt, false);
  ASSERT_TRUE(r.ok) << (r.errors.empty() ? "" : r.errors[0].message);
  const auto& s = d.suspension;
  const double M = d.body.car_mass_kg, mw = d.body.wheel_mass_kg;
  const double rest = s.max_length_m / (1 - s.min_compression_ratio);
  const double k = M * kG / (4 * (rest - s.grounded_length_m));
  const double kc = mw * s.max_collision_speed_m_per_s * s.max_collision_speed_m_per_s /
                    (s.max_penetration_m * s.max_penetration_m);
  const double c = s.damping_factor * 2 * std::sqrt(k * M / 4);
  const double cc = s.compressed_damping_factor * 2 * std::sqrt(kc * M / 4);
  const double ct = d.tyre.contact_damping_factor * 2 * std::sqrt(d.tyre.contact_stiffness_n_per_m * mw);
  const double m_eff = (M / 4 * mw) / (M / 4 + mw);
  const auto& p = r.physics;
  EXPECT_NEAR(p.suspension.rest_length_m, rest, kTol);
  EXPECT_NEAR(p.suspension.elasticity_n_per_m, k, kTol * k);
  EXPECT_NEAR(p.suspension.compressed_elasticity_n_per_m, kc, kTol * kc);
  EXPECT_NEAR(r.derived.requested_damper_n_s_per_m, c, kTol * c);
  EXPECT_NEAR(r.derived.requested_compressed_damper_n_s_per_m, cc, kTol * cc);
  EXPECT_NEAR(r.derived.requested_contact_damper_n_s_per_m, ct, kTol * ct);
  EXPECT_NEAR(p.suspension.damper_n_s_per_m, std::min(c, m_eff / dt), kTol * c);
  EXPECT_NEAR(p.suspension.compressed_damper_n_s_per_m, std::min(cc, m_eff / dt), kTol * cc);
  EXPECT_NEAR(p.tyre.contact_damper_n_s_per_m, std::min(ct, mw / dt), kTol * ct + kTol);
  EXPECT_NEAR(r.derived.suspension_reduced_mass_kg, m_eff, kTol);
  // Static equilibrium: the spring carries a quarter of the car at the grounded length.
  EXPECT_NEAR(p.suspension.elasticity_n_per_m * (p.suspension.rest_length_m - p.suspension.grounded_length_m),
              M * kG / 4, 1e-6);
  EXPECT_NEAR(p.tyre.spin_inertia_kg_m2, 0.5 * mw * d.tyre.radius_m * d.tyre.radius_m, kTol);
  const double L = d.body.body_length_m, W = d.body.body_width_m, H = d.body.body_height_m;
  EXPECT_NEAR(p.body.inertia_kg_m2.x(), M / 12 * (W * W + H * H), 1e-9 * M);
  EXPECT_NEAR(p.body.inertia_kg_m2.y(), M / 12 * (L * L + H * H), 1e-9 * M);
  EXPECT_NEAR(p.body.inertia_kg_m2.z(), M / 12 * (L * L + W * W), 1e-9 * M);
  EXPECT_DOUBLE_EQ(p.body.half_extents_m.x(), L / 2);
  EXPECT_DOUBLE_EQ(p.body.half_extents_m.y(), W / 2);
  EXPECT_DOUBLE_EQ(p.body.half_extents_m.z(), H / 2);
  EXPECT_DOUBLE_EQ(p.drivetrain.max_steer_angle_rad, d.drivetrain.max_steer_angle_deg * kPi / 180);
  EXPECT_DOUBLE_EQ(p.gravity_m_per_s2, kG);
  EXPECT_DOUBLE_EQ(p.tick_dt_s, dt);
}

TEST(TuningFormulas, DefaultTuningMatchesSeedFormulas) { expect_seed_formulas(default_designer_params(), 0.001); }

TEST(TuningFormulas, VariantTuningMatchesSeedFormulas) { expect_seed_formulas(test::variant_params(), 0.001); }

TEST(TuningFormulas, OtherTickDtMatchesSeedFormulas) { expect_seed_formulas(test::variant_params(), 0.002); }

TEST(TuningFormulas, DefaultsAreTheDocumentedOnes) {
  const DesignerParams d = default_designer_params();
  const SolveResult r = solve(d);
  ASSERT_TRUE(r.ok);
  // rest = 0.4 / 0.8 = 0.5 m; k = 1200 * 9.81 / (4 * 0.2) = 14715 N/m; kc = 10 * 25 / 0.0025 = 1e5 N/m.
  EXPECT_NEAR(r.physics.suspension.rest_length_m, 0.5, 1e-12);
  EXPECT_NEAR(r.physics.suspension.elasticity_n_per_m, 14715.0, 1e-9);
  EXPECT_NEAR(r.physics.suspension.compressed_elasticity_n_per_m, 1e5, 1e-6);
  EXPECT_NEAR(r.physics.suspension.damper_n_s_per_m, 0.5 * 2 * std::sqrt(14715.0 * 300.0), 1e-9);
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
