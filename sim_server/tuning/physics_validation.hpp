#pragma once
// Validation of physics parameters that did not come from solve(): those stored in a replay
// file (keyframes and recorded retunes) before the daemon runs with them. Every field must be
// finite, masses, lengths, stiffnesses and the tyre radius positive, counts inside the arrays,
// and tick_dt_s must equal the daemon's own step time (a file must not change the tick rate:
// 1000 s would stall the loop, 0 would spin it). Bounds are physical plausibility limits wide
// enough for any solved tuning; they are not the designer ranges.
#include <string>
#include <vector>

#include "sim_server/physics/car_params.hpp"
#include "sim_server/tuning/validation.hpp"

namespace tunesim {

// All problems (empty when valid); parameter names are the for_each_field names
// ("body.car_mass_kg", "tick_dt_s").
std::vector<Error> validate_physics(const PhysicsParams& params, double daemon_tick_dt_s);

}  // namespace tunesim
