#include "sim_server/tuning/mode_damping.hpp"

#include <cmath>

namespace tunesim {
namespace {

ModeDamping mode(const char* name, const char* moves, double m, double k, double c_requested, double c_effective) {
  ModeDamping d;
  d.mode = name;
  d.moves = moves;
  d.mass_kg = m;
  d.stiffness_n_per_m = k;
  d.requested_damper_n_s_per_m = c_requested;
  d.effective_damper_n_s_per_m = c_effective;
  const double critical = 2.0 * std::sqrt(k * m);
  d.requested_ratio = c_requested / critical;
  d.effective_ratio = c_effective / critical;
  return d;
}

}  // namespace

std::vector<ModeDamping> mode_damping(const DesignerParams& designer, const SolveResult& r) {
  const auto& q = r.derived;
  const auto& p = r.physics;
  const double quarter = q.quarter_mass_kg, wheel = designer.body.wheel_mass_kg;
  const double ks = q.elasticity_n_per_m, kc = q.compressed_elasticity_n_per_m;
  const double kt = designer.tyre.contact_stiffness_n_per_m;
  const double cs_req = q.requested_damper_n_s_per_m, cs = p.suspension.damper_n_s_per_m;
  const double ct_req = q.requested_contact_damper_n_s_per_m, ct = p.tyre.contact_damper_n_s_per_m;
  const double outside_req = cs_req + q.requested_compressed_damper_n_s_per_m;
  // The physics clamps the sum c_s + c_c again each tick outside the travel (solver.hpp).
  double outside = cs + p.suspension.compressed_damper_n_s_per_m;
  for (const auto& c : r.clamps) {
    if (c.parameter == "suspension.outside_travel_damper_n_s_per_m") outside = c.effective_n_s_per_m;
  }
  return {
      mode("ride", "quarter body M/4", quarter, ks, cs_req, cs),
      mode("wheel_hop", "wheel m_w", wheel, ks + kt, cs_req + ct_req, cs + ct),
      mode("body_on_stop", "quarter body M/4", quarter, ks + kc, outside_req, outside),
      mode("wheel_against_stop", "wheel m_w", wheel, ks + kc, outside_req, outside),
  };
}

double compressed_pair_wheel_ratio(const DesignerParams& designer, const SolveResult& r) {
  return r.derived.requested_compressed_damper_n_s_per_m /
         (2.0 * std::sqrt(r.derived.compressed_elasticity_n_per_m * designer.body.wheel_mass_kg));
}

}  // namespace tunesim
