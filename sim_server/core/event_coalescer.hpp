#pragma once
// Turns conditions that physics reports on every tick they hold (a wheel's contact solve not
// converging, a damper clamp binding, a wheel sliding, the chassis touching a blocker) into one
// event when the condition starts and one when it ends, with the number of ticks it lasted.
// Physics keeps reporting per tick (TickReport::events); what leaves step_world is coalesced.
//
// A condition ends once it has been absent for end_quiet_ticks(dt) ticks (0.1 s of sim time),
// so a condition that flickers on and off tick by tick is one start and one end, not hundreds.
// A car reset (requested, or after a non-finite state) ends every condition at once.
// The state is plain data in the world (snapshots, replays): it decides future events.
#include <array>
#include <cstdint>
#include <string>

#include "sim_server/physics/tick_inputs.hpp"
#include "sim_server/physics/car_state.hpp"

namespace tunesim {

// Conditions: 0-3 Newton not converged per wheel, 4-7 grip lost per wheel, 8 damper clamp,
// 9 blocker contact.
constexpr int kConditionCount = 2 * kWheelCount + 2;

struct ConditionState {
  bool active = false;         // a start was reported, its end not yet
  bool level = false;          // grip: set by GRIP_LOST, cleared by GRIP_REGAINED (edge reports)
  uint64_t started_tick = 0;   // tick of the start event
  uint64_t last_seen_tick = 0; // last tick the condition held
  double value = 0;            // the start's value (iterations, slip, impact speed)
};

struct EventCoalescerState {
  std::array<ConditionState, kConditionCount> conditions{};
  // Totals since the world was made (not reset with the car): ticks each condition held.
  uint64_t newton_failure_ticks = 0;  // wheel-ticks
  uint64_t grip_loss_ticks = 0;       // wheel-ticks
  uint64_t damper_clamp_ticks = 0;
  uint64_t blocker_contact_ticks = 0;
  uint64_t events_folded = 0;  // per-tick reports folded into a running condition
};

template <class V>
void for_each_field(EventCoalescerState& s, V&& visit) {
  for (int i = 0; i < kConditionCount; ++i) {
    const std::string base = "conditions[" + std::to_string(i) + "]";
    ConditionState& c = s.conditions[i];
    visit(base + ".active", c.active);
    visit(base + ".level", c.level);
    visit(base + ".started_tick", c.started_tick);
    visit(base + ".last_seen_tick", c.last_seen_tick);
    visit(base + ".value", c.value);
  }
  visit("newton_failure_ticks", s.newton_failure_ticks);
  visit("grip_loss_ticks", s.grip_loss_ticks);
  visit("damper_clamp_ticks", s.damper_clamp_ticks);
  visit("blocker_contact_ticks", s.blocker_contact_ticks);
  visit("events_folded", s.events_folded);
}

// Ticks of absence that end a condition: 0.1 s of sim time, at least 1.
uint64_t end_quiet_ticks(double tick_dt_s);

// Rewrites report.events of tick `tick` (the tick just simulated) in place: condition reports
// become start / end events, everything else passes through in order. blocker_contact: the
// chassis touches a blocker at the end of this tick.
void coalesce_events(EventCoalescerState& state, uint64_t tick, double tick_dt_s, bool blocker_contact,
                     TickReport& report);

}  // namespace tunesim
