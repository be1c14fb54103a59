#pragma once
// Clamp limits shared by the tuning solver (sim_server/tuning/damper_clamp.cpp) and the physics.
//
// A damper c acting alone on an effective mass m gives y' = -(c/m) y. One RK4 step multiplies y by
// R(-z), z = c dt / m, R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24. R(-z) is positive for every real z
// (an even-degree Taylor polynomial of e^-z), so RK4 never reverses the velocity; it is stable
// (|R| <= 1) up to z = 2.785293563 and the velocity grows beyond.
//
// Chosen criterion: z <= kDamperLimitZ = 1 for each damper, a margin of 2.785x. The margin is
// spent where two clamped dampers act on the same mass: suspension + tyre contact damper on the
// wheel (z <= 2 together), tread + brake damper on the wheel spin (z <= 1.5 together), with the
// springs' imaginary part still inside the RK4 region (checked by the tuning's stability report).
//
// Effective masses (the mass the damper's force really accelerates):
//   suspension and compressed damper: reduced mass (M/4 m_w) / (M/4 + m_w) of quarter car and wheel;
//   tyre contact damper: the wheel mass m_w (the ground does not move);
//   tyre longitudinal tread damper: spin inertia over r^2, I / r^2;
//   tyre lateral tread damper: quarter car plus wheel, M/4 + m_w.
#include <cstdint>

namespace tunesim {

constexpr double kRk4RealAxisLimitZ = 2.785293563405282;
constexpr double kDamperLimitZ = 1.0;

// Largest damper (N s/m; N m s/rad when effective_mass_kg is an inertia in kg m^2) that the rule
// above allows on effective_mass_kg (> 0) at the tick dt_s (> 0): kDamperLimitZ * m / dt.
double damper_limit_n_s_per_m(double effective_mass_kg, double dt_s);

// One damper against its limit.
struct ClampCheck {
  double requested = 0;  // N s/m
  double allowed = 0;    // damper_limit_n_s_per_m(m_eff, dt)
  double effective = 0;  // min(requested, allowed)
  bool binds = false;    // requested > allowed
};
ClampCheck check_damper(double requested, double effective_mass_kg, double dt_s);

// Run-time clamps, reported by name in CarCounters::clamps.
enum class ClampName : uint8_t {
  SuspensionDamper = 0,       // suspension damper inside the travel
  CompressedDamper = 1,       // suspension + compressed damper outside the travel
  TyreContactDamper = 2,      // tyre normal damper
  TyreLongitudinalSlope = 3,  // low-speed longitudinal slip slope C_x / v_low (tread damper)
  TyreLateralSlope = 4,       // low-speed lateral slip slope C_a / v_low (tread damper)
};
constexpr int kClampCount = 5;
// "suspension_damper", "compressed_damper", "tyre_contact_damper", "tyre_longitudinal_slope",
// "tyre_lateral_slope".
const char* clamp_name(ClampName c);

}  // namespace tunesim
