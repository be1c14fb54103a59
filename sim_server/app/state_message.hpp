#pragma once
// World -> STATE message, tick events -> EVENTS message (msgs/state_t.lcm, events_t.lcm).
#include <cstdint>

#include <tunesim/events_t.hpp>
#include <tunesim/state_t.hpp>

#include "sim_server/core/sim_loop.hpp"

namespace tunesim::app {

struct StateExtras {
  int8_t replay_mode = 0;       // 0 live, 1 recording, 2 replaying
  int64_t tuning_revision = 0;
};

void fill_state(const SimLoop& loop, const StateExtras& extras, tunesim::state_t& out);
// Upper-case event name as in msgs/README.md, e.g. "GEAR_SHIFT".
const char* event_name(SimEventKind kind);
void fill_events(const World& world, const TickReport& report, tunesim::events_t& out);

}  // namespace tunesim::app
