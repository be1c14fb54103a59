#pragma once
// JSON views of a tuning: designer parameters by section, derived quantities named with units,
// damper clamps, stability report, and every PhysicsParams field by its reflected name.
#include <nlohmann/json.hpp>

#include "sim_server/tuning/designer_params.hpp"
#include "sim_server/tuning/solver.hpp"

namespace tunesim {

// {"body": {"car_mass_kg": 1200, ...}, "suspension": {...}, "tyre": {...}, "drivetrain": {...}}
nlohmann::json designer_to_json(const DesignerParams& params);

// {"ok", "forced", "tick_dt_s", "gravity_m_per_s2", "designer", "derived", "damper_clamps",
//  "stability", "binding_limits", "physics", "errors"}; derived and physics only when valid.
nlohmann::json solve_result_to_json(const DesignerParams& designer, const SolveResult& result);

}  // namespace tunesim
