#pragma once
// The processors for tunesim's world: tick, chassis, wheels, drivetrain, counters, input,
// tuning, trails. Registered by the app and the tools, never by the replay system itself.
#include "sim_server/replay/snapshot_processor.hpp"

namespace tunesim {

// Adds one processor per World component, in a fixed order.
void register_world_processors(SnapshotRegistry& registry);

}  // namespace tunesim
