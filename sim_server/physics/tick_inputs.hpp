#pragma once
// What one tick consumes besides the previous state, and what it reports. The replay system
// records TickInputs per tick (or overrides them from history while replaying).
#include <cstdint>
#include <optional>
#include <vector>

#include "sim_server/physics/input.hpp"
#include "sim_server/physics/car_params.hpp"

namespace tunesim {

struct TickInputs {
  InputValues values;                   // values in force for this tick
  std::vector<InputEvent> events;       // applied on this tick, in this order
  std::optional<PhysicsParams> tuning;  // applied at the start of this tick, before physics
};

enum class SimEventKind : uint8_t {
  GearShift = 1,      // value = new gear
  BlockerHit = 2,     // value = impact normal speed, m/s
  GripLost = 3,       // wheel started sliding; value = slip speed, m/s
  GripRegained = 4,   // after coalescing (event_coalescer.hpp): value = ticks the slide lasted
  DamperClamp = 5,    // a runtime clamp bound (damper, brake); value = requested / allowed
  NewtonNotConverged = 6,  // value = iterations used
  CarReset = 7,
  TuningApplied = 8,
  StateNotFinite = 9,  // the integration produced NaN / Inf (e.g. a forced unstable tuning): car reset
  // Ends of coalesced conditions (event_coalescer.hpp): value = ticks the condition lasted.
  NewtonConverged = 10,
  DamperClampEnded = 11,
  BlockerContactEnded = 12,
};
const char* to_string(SimEventKind k);

struct SimEvent {
  SimEventKind kind;
  int32_t wheel = -1;  // -1 when not about a wheel
  double value = 0;
};

// Filled by step_world; cleared at the start of each tick.
struct TickReport {
  std::vector<SimEvent> events;
};

}  // namespace tunesim
