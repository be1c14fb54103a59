#include "sim_server/tuning/limit_advice.hpp"

#include <cmath>
#include "sim_server/core/det_math.hpp"
#include <cstdio>

#include "sim_server/tuning/mode_damping.hpp"
#include "sim_server/tuning/parameter_table.hpp"

namespace tunesim {
namespace {

std::string percent(double part, double whole) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f %%", whole > 0 ? 100.0 * part / whole : 0.0);
  return buf;
}

std::string ratio_text(double z) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", z);
  return buf;
}

std::string ticks_of_lap(uint64_t n, const LapLimitUse& lap) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "%llu of %llu ticks (%.2f %% of the lap%s)", static_cast<unsigned long long>(n),
                static_cast<unsigned long long>(lap.ticks), lap.ticks ? 100.0 * double(n) / double(lap.ticks) : 0.0,
                n == 0 ? ": it does not matter on this lap" : "");
  return buf;
}

std::string outside_travel_split(const LapLimitUse& lap) {
  return std::to_string(lap.below_min_length_ticks) + " ticks with a wheel below min_length_m (on the bump stop), " +
         std::to_string(lap.above_max_length_ticks) + " beyond max_length_m (hanging)";
}

const ModeDamping& find_mode(const std::vector<ModeDamping>& modes, const std::string& name) {
  for (const auto& m : modes)
    if (m.mode == name) return m;
  return modes.front();
}

// What a clamp takes away from one mode's damping ratio, and whether that is visible.
std::string ratio_cost(const ModeDamping& m) {
  std::string text = m.mode + " damping ratio (" + m.moves + " " + format_short(m.mass_kg) + " kg on " +
                     format_short(m.stiffness_n_per_m) + " N/m, c / (2 sqrt(k m))) " + ratio_text(m.effective_ratio) +
                     " instead of the requested " + ratio_text(m.requested_ratio);
  if (m.effective_ratio >= 1.0) return text + ": still at least critical, the clamp does not make it bounce";
  if (m.requested_ratio >= 1.0) return text + ": under-damped where the tuning asked for at least critical";
  return text + ": less damped than asked";
}

// Designer factor at which a damper f 2 sqrt(k m) equals `available` (N s/m).
double factor_at(double available_n_s_per_m, double k, double m) { return available_n_s_per_m / (2.0 * std::sqrt(k * m)); }

const DamperClamp* find_clamp(const SolveResult& r, const std::string& parameter) {
  for (const auto& c : r.clamps)
    if (c.parameter == parameter) return &c;
  return nullptr;
}

std::string mass_and_tick_changes(const DesignerParams& d, const DamperClamp& c, double dt_s) {
  return "or raise body.wheel_mass_kg (now " + format_short(d.body.wheel_mass_kg) + " kg): the limit is m_eff / dt = " +
         format_short(c.effective_mass_kg) + " kg / " + format_short(dt_s) +
         " s and m_eff grows with the wheel mass; or a shorter tick (--dt): the limit is inversely proportional to dt";
}

void advise_clamps(const DesignerParams& d, const SolveResult& r, const std::vector<ModeDamping>& modes,
                   const LapLimitUse* lap, std::vector<LimitAdvice>& out) {
  const auto& q = r.derived;
  const auto& s = d.suspension;
  const double dt = r.physics.tick_dt_s;
  const DamperClamp* damper = find_clamp(r, "suspension.damper_n_s_per_m");
  const DamperClamp* compressed = find_clamp(r, "suspension.compressed_damper_n_s_per_m");
  const DamperClamp* contact = find_clamp(r, "tyre.contact_damper_n_s_per_m");
  const DamperClamp* outside = find_clamp(r, "suspension.outside_travel_damper_n_s_per_m");
  const std::string cf = "suspension.compressed_damping_factor";
  const std::string cf_now = " (now " + format_short(s.compressed_damping_factor) + ")";

  if (damper && damper->binds) {
    LimitAdvice a;
    a.limit = damper->parameter;
    a.summary = "suspension damper " + format_short(damper->requested_n_s_per_m) + " N s/m clamped to " +
                format_short(damper->limit_n_s_per_m) + " N s/m (" +
                percent(damper->limit_n_s_per_m, damper->requested_n_s_per_m) + ")";
    a.how_often = "always: the solved damper is the clamped value, acting on every wheel every tick";
    if (lap) a.how_often += " (all " + std::to_string(lap->ticks) + " ticks of the lap)";
    a.cost = ratio_cost(find_mode(modes, "ride"));
    const double f_star = factor_at(damper->limit_n_s_per_m, q.elasticity_n_per_m, q.quarter_mass_kg);
    a.changes.push_back("lower suspension.damping_factor below " + format_short(f_star) + " (now " +
                        format_short(s.damping_factor) + "): the damper then fits under the limit and the ride "
                        "damping ratio equals the factor");
    a.changes.push_back("or soften the spring (c_s = f 2 sqrt(k_s M/4)): lower suspension.grounded_length_m, or raise "
                        "suspension.max_length_m or suspension.min_compression_ratio (k_s = car_mass g / (4 (rest "
                        "length - grounded_length)), rest length = max_length_m / (1 - min_compression_ratio))");
    a.changes.push_back(mass_and_tick_changes(d, *damper, dt));
    a.note = cf + " has no effect at all while the suspension damper alone is at the limit: outside the travel "
                  "the sum c_s + c_c is clamped to the same limit";
    out.push_back(a);
  }
  if (compressed && compressed->binds) {
    LimitAdvice a;
    a.limit = compressed->parameter;
    a.summary = "compressed damper " + format_short(compressed->requested_n_s_per_m) + " N s/m clamped to " +
                format_short(compressed->limit_n_s_per_m) + " N s/m (" +
                percent(compressed->limit_n_s_per_m, compressed->requested_n_s_per_m) + ")";
    a.how_often = "only outside the travel [min_length_m, max_length_m]";
    if (lap) a.how_often += "; on the lap " + ticks_of_lap(lap->outside_travel_ticks, *lap) + ": " + outside_travel_split(*lap);
    a.cost = outside && outside->binds ? "none of its own: outside the travel the physics applies c_s + c_c clamped "
                                         "again (suspension.outside_travel_damper_n_s_per_m below)"
                                       : ratio_cost(find_mode(modes, "wheel_against_stop"));
    const double f_star = factor_at(compressed->limit_n_s_per_m, q.compressed_elasticity_n_per_m, q.quarter_mass_kg);
    a.changes.push_back("lower " + cf + " below " + format_short(f_star) + cf_now);
    a.changes.push_back("or raise suspension.max_penetration_m (now " + format_short(s.max_penetration_m) +
                        " m) or lower suspension.max_collision_speed_m_per_s (now " +
                        format_short(s.max_collision_speed_m_per_s) +
                        " m/s): k_c = m_w v^2 / p^2, so c_c is proportional to v / p");
    a.changes.push_back(mass_and_tick_changes(d, *compressed, dt));
    out.push_back(a);
  }
  if (outside && outside->binds) {
    const double requested = q.requested_damper_n_s_per_m + q.requested_compressed_damper_n_s_per_m;
    LimitAdvice a;
    a.limit = outside->parameter;
    a.summary = "damper + compressed damper outside the travel " + format_short(requested) + " N s/m clamped to " +
                format_short(outside->limit_n_s_per_m) + " N s/m (" + percent(outside->limit_n_s_per_m, requested) + ")";
    a.how_often = "every tick a wheel spends outside its travel";
    if (lap) {
      a.how_often += "; on the lap the runtime clamp bound on " + ticks_of_lap(lap->damper_clamp_ticks, *lap) + " (" +
                     outside_travel_split(*lap) + ")";
    }
    a.cost = ratio_cost(find_mode(modes, "wheel_against_stop")) + "; " + ratio_cost(find_mode(modes, "body_on_stop"));
    // Room the compressed damper has once the suspension damper is counted.
    const double room = outside->limit_n_s_per_m - r.physics.suspension.damper_n_s_per_m;
    const double f0 = factor_at(room, q.compressed_elasticity_n_per_m, q.quarter_mass_kg);
    if (room > 0) {
      a.changes.push_back("lower " + cf + " below " + format_short(f0) + cf_now +
                          " to stop the clamp binding (c_s + c_c = m_eff / dt there)");
      a.changes.push_back("or lower suspension.damping_factor (now " + format_short(s.damping_factor) + "): the "
                          "suspension damper takes " + format_short(r.physics.suspension.damper_n_s_per_m) +
                          " N s/m of the " + format_short(outside->limit_n_s_per_m) + " N s/m");
      a.note = "lowering " + cf + " from " + format_short(s.compressed_damping_factor) + " to any value above " +
               format_short(f0) + " leaves the physics identical: outside the travel it applies min(c_s + c_c, m_eff / dt) = " +
               format_short(outside->limit_n_s_per_m) + " N s/m";
    } else {
      const double fs = factor_at(outside->limit_n_s_per_m, q.elasticity_n_per_m, q.quarter_mass_kg);
      a.changes.push_back("lower suspension.damping_factor below " + format_short(fs) + " (now " +
                          format_short(s.damping_factor) + ") first: the suspension damper alone fills the limit");
      a.note = "no " + cf + " changes anything: the suspension damper alone is at the limit";
    }
    a.changes.push_back("to keep the damping at the stop instead, raise the limit: " +
                        mass_and_tick_changes(d, *outside, dt).substr(3) +
                        " (c_c grows only with sqrt(m_w), the limit with m_w)");
    out.push_back(a);
  }
  if (contact && contact->binds) {
    LimitAdvice a;
    a.limit = contact->parameter;
    a.summary = "tyre contact damper " + format_short(contact->requested_n_s_per_m) + " N s/m clamped to " +
                format_short(contact->limit_n_s_per_m) + " N s/m (" +
                percent(contact->limit_n_s_per_m, contact->requested_n_s_per_m) + ")";
    a.how_often = "always while a tyre touches the ground";
    a.cost = ratio_cost(find_mode(modes, "wheel_hop"));
    const double f_star = factor_at(contact->limit_n_s_per_m, d.tyre.contact_stiffness_n_per_m, d.body.wheel_mass_kg);
    a.changes.push_back("lower tyre.contact_damping_factor below " + format_short(f_star) + " (now " +
                        format_short(d.tyre.contact_damping_factor) + ")");
    a.changes.push_back("or lower tyre.contact_stiffness_n_per_m (now " + format_short(d.tyre.contact_stiffness_n_per_m) +
                        " N/m): the threshold is sqrt(m_w / k_t) / (2 dt)");
    a.changes.push_back(mass_and_tick_changes(d, *contact, dt));
    out.push_back(a);
  }
}

// Which designer parameters make one mode stiffer or more damped.
std::vector<std::string> mode_changes(const DesignerParams& d, const std::string& regime, const ModeReport& m) {
  std::vector<std::string> changes;
  if (!m.oscillatory) {
    changes.push_back("lower the dampers of this regime (an overdamped real eigenvalue left of -2.785 / dt): "
                      "suspension.damping_factor" +
                      std::string(regime == "compressed" ? ", suspension.compressed_damping_factor" : "") +
                      (m.label == "wheel" ? ", tyre.contact_damping_factor" : ""));
  } else if (m.label == "wheel") {
    if (regime == "compressed") {
      changes.push_back("soften the compressed spring: raise suspension.max_penetration_m (now " +
                        format_short(d.suspension.max_penetration_m) + " m) or lower "
                        "suspension.max_collision_speed_m_per_s (k_c = m_w v^2 / p^2)");
    }
    changes.push_back("lower tyre.contact_stiffness_n_per_m (now " + format_short(d.tyre.contact_stiffness_n_per_m) +
                      " N/m) or raise body.wheel_mass_kg (now " + format_short(d.body.wheel_mass_kg) +
                      " kg): the wheel mode's frequency is sqrt(k / m_w)");
  } else {
    changes.push_back("soften the suspension spring: lower suspension.grounded_length_m or raise suspension.max_length_m "
                      "(a longer rest length)");
  }
  changes.push_back("or a shorter tick: --dt below " + format_short(m.max_stable_dt_s) + " s (the mode's max_stable_dt_s)");
  return changes;
}

void advise_stability(const DesignerParams& d, const SolveResult& r, std::vector<LimitAdvice>& out) {
  const double dt = r.physics.tick_dt_s;
  for (const RegimeReport* reg : {&r.stability.effective.normal, &r.stability.effective.compressed}) {
    for (const auto& m : reg->modes) {
      if (m.stable) continue;
      LimitAdvice a;
      a.limit = "stability.effective." + reg->regime + "." + m.label;
      a.summary = reg->regime + " " + m.label + " mode unstable under RK4: |R(lambda dt)| = " +
                  format_short(m.rk4_amplification) + " > 1";
      a.how_often = "every tick the mode is excited: it grows by a factor " + format_short(m.rk4_amplification) +
                    " per tick, " + format_short(det::pow(m.rk4_amplification, 1.0 / dt)) + " per second";
      a.cost = r.forced ? "accepted with --force: the state diverges and the world resets the car when it is no longer "
                          "finite"
                        : "refused (--force to accept)";
      a.changes = mode_changes(d, reg->regime, m);
      out.push_back(a);
    }
    if (!reg->naive_bound_passes) {
      LimitAdvice a;
      a.limit = "stability.effective." + reg->regime + ".naive_bound";
      a.summary = "the seed's undamped bound dt 2 pi / period < 2.828 fails in the " + reg->regime + " regime";
      a.how_often = "not a runtime limit";
      a.cost = reg->stable ? "none: the RK4 eigen analysis, which includes the damping, finds every mode stable"
                           : "the RK4 eigen analysis finds an unstable mode (above)";
      out.push_back(a);
    }
  }
  for (const RegimeReport* reg : {&r.stability.requested.normal, &r.stability.requested.compressed}) {
    const RegimeReport& eff = reg == &r.stability.requested.normal ? r.stability.effective.normal : r.stability.effective.compressed;
    if (reg->stable || !eff.stable) continue;
    LimitAdvice a;
    a.limit = "stability.requested." + reg->regime;
    a.summary = "the requested (unclamped) " + reg->regime + " regime is unstable under RK4";
    a.how_often = "never at run time";
    a.cost = "none: the damper clamps bring every mode inside the RK4 region";
    out.push_back(a);
  }
}

void advise_clearance(const DesignerParams& d, const SolveResult& r, const BodyClearance& c, const LapLimitUse* lap,
                      std::vector<LimitAdvice>& out) {
  if (c.touches_at_rest) {
    LimitAdvice a;
    a.limit = "body.ground_clearance_at_rest_m";
    a.summary = "the body underside sits " + format_short(-c.underside_idle_m) + " m below the road at rest";
    a.how_often = "always";
    a.cost = r.forced ? "accepted with --force: the body box is inside the road surface"
                      : "refused (--force to accept)";
    a.changes.push_back(clearance_remedies(d, -c.underside_idle_m, "suspension.grounded_length_m"));
    out.push_back(a);
  }
  if (c.scrapes_at_full_compression) {
    LimitAdvice a;
    a.limit = "body.ground_clearance_full_compression_m";
    a.summary = "at full compression the body underside is " + format_short(-c.underside_full_compression_m) +
                " m below the road: the body reaches the road at suspension length " + format_short(c.touch_length_m) +
                " m, before the bump stop at suspension.min_length_m " + format_short(d.suspension.min_length_m) + " m";
    a.how_often = "whenever a suspension is shorter than " + format_short(c.touch_length_m) + " m";
    if (lap) {
      a.how_often += "; on the lap the shortest suspension was " + format_short(lap->min_suspension_length_m) + " m (" +
                     (lap->min_suspension_length_m < c.touch_length_m ? "the body reached the road"
                                                                       : "the body did not reach the road") +
                     ", flat-ground estimate)";
    }
    a.cost = "the body scrapes before the suspension reaches its bump stop";
    a.changes.push_back(clearance_remedies(d, -c.underside_full_compression_m, "suspension.min_length_m"));
    out.push_back(a);
  }
}

}  // namespace

std::vector<LimitAdvice> advise_limits(const DesignerParams& designer, const SolveResult& result,
                                       const BodyClearance& clearance, const LapLimitUse* lap) {
  std::vector<LimitAdvice> out;
  if (result.clamps.empty()) return out;  // invalid input: nothing was solved
  const std::vector<ModeDamping> modes = mode_damping(designer, result);
  advise_clamps(designer, result, modes, lap, out);
  advise_stability(designer, result, out);
  advise_clearance(designer, result, clearance, lap, out);
  return out;
}

}  // namespace tunesim
