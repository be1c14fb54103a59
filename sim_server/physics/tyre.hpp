#pragma once
// Tyre at the contact patch P = C - r n (wheel centre C, radius r, contact normal n).
//
// Normal force: N = max(0, k_t p - c_t v_n), p = r - (C - S).n the penetration, v_n = v_P.n.
//
// Tangential force: a tread (brush) whose deflection e = (e_x, e_y) in the wheel's ground frame
// (f forward, s = n x f to the left) is anchored on the ground while it holds:
//   u   = (v_P.f - spin r, v_P.s)       slip velocity of the tread against the ground at P,
//                                       v_P the full rigid-body velocity of the patch point
//   e'  = u - (|v_x| / sigma) e         the tread is carried through the patch by rolling,
//                                       sigma = relaxation length (kRelaxationLengthPerRadius r)
//   F   = -k(N) e - c e',  k(N) = (C / sigma) min(N / N_0, kMaxLoadRatio)
// Rolling at |v_x| > 0 the steady state is e = sigma u / |v_x|, F = -C(N) u / |v_x|: the slip-ratio
// and slip-angle model (F_x = C_x (spin r - v_x) / |v_x|, F_y = -C_a v_y / |v_x|). At rest the
// rolling term vanishes and the tread is a spring anchored on the ground: static friction, no creep.
//
// Load: C_x = longitudinal_stiffness_n and C_a = cornering_stiffness_n_per_rad are the slopes at
// the static wheel load on flat ground, N_0 = (M/4 + m_w) g, and scale with the load N. Brush
// theory (Pacejka, Tyre and Vehicle Dynamics, ch. 3): C_a = 2 c_p a^2 with a the half length of
// the patch, and a circle of radius r pressed in by p has a^2 = 2 r p - p^2 ~ 2 r p, p = N / k_t:
// the slope is proportional to the load, so every wheel reaches its friction circle
// (|F| = mu N) at the same slip, whatever the load transfer. With a load-independent slope the
// unloaded inner wheels of a cornering car saturate first (at 2 x the gym bank's design speed
// they would need 3.8 kN of the 2.6 kN their 2.4 kN load can give while the car as a whole uses
// 0.68 of its grip). Above kMaxLoadRatio N_0 (impacts, landings) the slope stops growing: real
// tyres' slope peaks near 2-3 N_0 as the carcass, not the patch, limits it, and the cap bounds the
// tread's stiffness for the integrator (its modes in tunesim-tune are taken at the cap).
// The damper c = C / low_speed_m_per_s is the seed's low-speed slip slope (at N_0); it only acts
// while e changes (e' = 0 in steady rolling) and is clamped with the mass it accelerates: I / r^2
// longitudinally, M/4 + m_w laterally ("tyre_longitudinal_slope", "tyre_lateral_slope").
// Friction circle: |F| <= mu N; beyond it F is scaled onto the circle (sliding) and after the
// tick the deflection is released to |k(N) e| <= mu N (the anchor slips), so sliding never stores
// force; with k proportional to N that is a fixed deflection, mu N_0 sigma / C; e = 0 in the air.
#include "sim_server/physics/car_params.hpp"
#include "sim_server/physics/clamp_limits.hpp"

namespace tunesim {

// Relaxation length over tyre radius: about 1 for passenger tyres (Pacejka, Tyre and Vehicle
// Dynamics, ch. 7: sigma ~ 0.5..1.5 r).
constexpr double kRelaxationLengthPerRadius = 1.0;

// Load over the static load N_0 above which the tread slope stops growing (see above).
constexpr double kMaxLoadRatio = 3.0;

// Per-tuning tread coefficients (computed once per tick from the params).
struct TreadCoefficients {
  double relaxation_length_m = 0;
  double stiffness_x_n_per_m = 0, stiffness_y_n_per_m = 0;  // C / sigma at the static load N_0
  double static_load_n = 0;                                 // N_0 = (M/4 + m_w) g
  double friction_coefficient = 0;
  ClampCheck damper_x, damper_y;  // requested C / v_low against the limit
};
TreadCoefficients tread_coefficients(const PhysicsParams& p, double dt_s);

struct TreadForce {
  double fx_n = 0, fy_n = 0;      // along f and s, on the tyre from the ground
  double ex_rate = 0, ey_rate = 0;  // e' (m/s)
  bool sliding = false;           // the friction circle limited F
};
// min(N / N_0, kMaxLoadRatio): the factor on the tread slope at normal load N (>= 0).
double tread_load_ratio(const TreadCoefficients& c, double normal_n);

// normal_n = N; vx_m_per_s = v_P.f; ux, uy the slip velocity u; ex, ey the deflection.
TreadForce tread_force(const TreadCoefficients& c, double normal_n, double vx_m_per_s, double ux_m_per_s,
                       double uy_m_per_s, double ex_m, double ey_m);

// After the tick: keeps |k(N) e| <= mu N (the anchor slips to the friction circle; e = 0 in the air).
void release_tread(const TreadCoefficients& c, double normal_n, double& ex_m, double& ey_m);

// N = max(0, k_t p - c_t v_n) with the contact damper clamped on the wheel mass.
double tyre_normal_force_n(const TyreParams& t, double contact_damper_n_s_per_m, double penetration_m,
                           double normal_velocity_m_per_s);

// Static deflection (m, along f and s) whose spring force -k(N) e carries force_x_n, force_y_n
// at normal load normal_n > 0.
void tread_deflection_for_force(const TreadCoefficients& c, double normal_n, double force_x_n, double force_y_n,
                                double& ex_m, double& ey_m);

}  // namespace tunesim
