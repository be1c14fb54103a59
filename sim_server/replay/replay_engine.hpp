#pragma once
// Re-simulation from recorded history with step_world, shared by the live replay system and
// offline verify: seek (keyframe + re-simulation), verified replay with a CRC check on every
// snapshot tick, and desync localisation (re-run from the last matching snapshot with a hash
// after every tick, compared with the hashes recorded after every tick).
#include <cstdint>
#include <optional>
#include <string>

#include "sim_server/core/world_step.hpp"
#include "sim_server/replay/desync.hpp"
#include "sim_server/replay/recording.hpp"
#include "sim_server/util/result.hpp"

namespace tunesim {

// Applies the fault (if any, and if its tick is the world's tick) to the world.
void apply_fault(const SnapshotRegistry& registry, const FaultInjection* fault, World& world);

// world := recorded state at tick: the keyframe at or before tick, then re-simulation.
// Ok, or an Error that names the tick and the history range (field "tick"). With densify, the states
// passed on snapshot ticks whose CRC matches the record are stored there as keyframes, so the
// next scrub nearby re-simulates less.
Result<void> seek(const SnapshotRegistry& registry, const Track& track, const Recording& rec, uint64_t tick,
                 World& world, KeyframeStore* densify = nullptr);

// Finds the first diverging tick between last_matching (world_at_last_matching is that state)
// and detected_at (where replayed_at_detected mismatched the recorded CRC).
DesyncReport localise_desync(const SnapshotRegistry& registry, const Track& track, const Recording& rec,
                             const World& world_at_last_matching, const Snapshot& replayed_at_detected,
                             const FaultInjection* fault);

struct VerifyOptions {
  std::optional<uint64_t> from_tick;  // default: first tick; starts at the keyframe at or before
  std::optional<uint64_t> to_tick;    // default: last tick
  std::optional<FaultInjection> fault;
};
// A verification that ran; a desync is a finding, not an error.
struct VerifyResult {
  uint64_t from_tick = 0, to_tick = 0;
  uint64_t ticks_simulated = 0;
  uint64_t snapshots_compared = 0;    // CRC records compared (all matched unless desync)
  std::optional<DesyncReport> desync;
  bool matched() const { return !desync; }  // every compared CRC matched the record
};
// The run, or an Error when it cannot run (from_tick / to_tick / inject-desync out of range,
// no or a bad keyframe).
Result<VerifyResult> verify_recording(const SnapshotRegistry& registry, const Track& track, const Recording& rec,
                                      const VerifyOptions& options);

}  // namespace tunesim
