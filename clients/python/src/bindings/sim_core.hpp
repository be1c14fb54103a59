#pragma once
// tunesim.Sim's engine: a World on a Track stepped with step_world (the daemon's gameplay /
// physics system) on the caller's thread, with inputs, events and retunes applied at the next
// tick boundary as the daemon's input system applies them. Snapshots and CRCs are the replay
// module's (register_world_processors + take_snapshot), so they equal what the daemon records.
// No Python types here: the binding converts and releases the GIL around step().
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "sim_server/physics/tick_inputs.hpp"
#include "sim_server/core/world.hpp"
#include "sim_server/driver/path_follower.hpp"
#include "sim_server/physics/track.hpp"
#include "sim_server/replay/snapshot.hpp"
#include "tuning_spec.hpp"

namespace tunesim::py {

// Extra STATE fields the daemon takes from its loop and replay system rather than the world.
struct StateMessageOptions {
  bool paused = false;
  int run_mode = 0;          // RunMode: 0 real time, 1 factor, 2 as fast as possible
  double speed_factor = 1.0;
  int replay_mode = 0;       // 0 live, 1 recording, 2 replaying
  int64_t tuning_revision = 0;
};

class SimCore {
 public:
  // Throws std::invalid_argument with the loader's or solver's message.
  SimCore(const std::string& track_path, const TuningSpec& tuning);

  void step(uint64_t ticks);
  // Held from the next tick on; throws std::invalid_argument naming the field, value and range.
  void set_input(const InputValues& values);
  // Applied once, on the next tick, in call order. ResetCar also puts the held inputs to neutral.
  void queue_event(InputEvent event);
  // New tuning in force from the next tick (the daemon's SET_TUNING); throws on a bad tuning.
  void retune(const TuningSpec& tuning);

  // The world's state as doubles in state_layout() order (bools 0 / 1); out has state_size() slots.
  void write_state(std::span<double> out) const;
  static const std::vector<std::pair<std::string, std::vector<size_t>>>& state_layout();
  static size_t state_size();

  Snapshot snapshot() const;
  // Throws std::invalid_argument when the snapshot does not fit the registry; the world is unchanged.
  void restore(const Snapshot& snap);
  const SnapshotRegistry& registry() const { return registry_; }
  // The encoded state_t as the daemon publishes it, without the authentication tag (zero).
  std::vector<uint8_t> state_message(const StateMessageOptions& options) const;

  // The inputs the closed-loop path follower (default settings, as tunesim-bench and the scripted
  // lap use it) would apply now. Its progress is not part of the world or its snapshots.
  InputValues path_follower_inputs();
  bool lap_completed() const { return follower_ && follower_->lap_completed(); }

  const World& world() const { return world_; }
  const InputValues& held_inputs() const { return pending_.values; }
  const Track& track() const { return track_; }
  const ResolvedTuning& tuning() const { return tuning_; }
  const TickReport& last_report() const { return report_; }

 private:
  Track track_;
  World world_;
  TickInputs pending_;   // what the next tick consumes
  TickReport report_;
  ResolvedTuning tuning_;
  SnapshotRegistry registry_;
  std::unique_ptr<PathFollower> follower_;  // created on first use; refers to track_
};

}  // namespace tunesim::py
