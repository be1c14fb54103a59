#pragma once
// The gameplay/physics system of the pipeline: one tick of the world from its inputs.
// Deterministic: depends only on the world, the track and the tick inputs.
#include "sim_server/physics/tick_inputs.hpp"
#include "sim_server/core/world.hpp"
#include "sim_server/physics/track.hpp"

namespace tunesim {

// A world at rest at the track's start pose with the given tuning, tick 0.
World make_world(const Track& track, const PhysicsParams& params);
// Car back to the start pose, at rest (tick, tuning and trails are kept).
void reset_car(World& world, const Track& track);
// Advances the world by one tick of world.params.tick_dt_s.
void step_world(World& world, const Track& track, const TickInputs& inputs, TickReport& report);

}  // namespace tunesim
