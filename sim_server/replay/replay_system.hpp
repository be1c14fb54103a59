#pragma once
// The replay system of the tick pipeline (a SimLoop TickHook): records history and snapshots,
// reverts / scrubs, replays with CRC checks and desync localisation, takes over, and saves /
// loads replay files (FORMAT.md). All public methods run on the sim thread only: the daemon
// calls them from commands it post()s to the SimLoop. Every call returns a Result<ReplayDone>
// whose Error names the field, the value and the allowed range.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sim_server/core/sim_loop.hpp"
#include "sim_server/replay/desync.hpp"
#include "sim_server/replay/journal_file.hpp"
#include "sim_server/replay/replay_file.hpp"
#include "sim_server/replay/snapshot_processor.hpp"

namespace tunesim {

enum class ReplayMode : uint8_t {
  Live = 0,       // no history is being written (recording off)
  Recording = 1,  // live inputs drive the sim and are recorded
  Replaying = 2,  // inputs come from history; live inputs the replay owns are cleared
};
const char* to_string(ReplayMode m);

struct ReplayConfig {
  uint32_t snapshot_interval_ticks = 100;          // [1, 1000000]; 1 = every tick
  uint64_t history_budget_bytes = 256ull << 20;    // [8 MiB, 64 GiB]: everything the history holds in memory;
                                                   // past it the oldest ticks are dropped (the journal keeps them)
  uint64_t keyframe_budget_bytes = 64ull << 20;    // [1 MiB, history_budget_bytes]; older keyframes are thinned past it
  std::string journal_path;                        // crash-safe append-only journal; empty = none
  int64_t journal_flush_interval_ns = 50000000;    // [1 ms, 100 ms] of loop clock time
  JournalSync journal_sync = JournalSync::Interval;  // how often the journal is also fdatasync'ed
  int64_t journal_sync_interval_ms = 100;          // [1, 60000], JournalSync::Interval
  uint32_t journal_keyframe_every_snapshots = 100; // [1, 1000000]: journal keeps every n-th keyframe
  uint32_t save_keyframe_every_snapshots = 5;      // [1, 1000000]: saved files keep every n-th keyframe
  std::string track_name;                          // stored in files
  std::string track_toml;                          // track file text, stored in files; load() requires a match
  std::optional<FaultInjection> inject_desync;     // off by default
};
// The error names the field, the value and the allowed range.
Result<void> validate_replay_config(const ReplayConfig& config, const SnapshotRegistry& registry);

// What a successful ReplaySystem call reports.
struct ReplayDone {
  uint64_t tick = 0;     // world tick after the call
  uint64_t bytes = 0;    // save / serialize / load: file size in bytes, else 0
  std::string warning;   // e.g. "file written by a different build: ..."; empty when none
};

struct HistoryInfo {
  ReplayMode mode = ReplayMode::Live;
  bool recording_enabled = false;
  bool has_history = false;
  uint64_t first_tick = 0;        // earliest state in history
  uint64_t last_tick = 0;         // latest state in history
  uint64_t current_tick = 0;      // world tick
  uint64_t replay_to_tick = 0;    // Replaying: the replay pauses the loop after this tick
  uint64_t snapshot_count = 0;    // snapshot CRC records (one per snapshot tick)
  uint64_t keyframe_count = 0;    // snapshots whose full state is retained (revert targets)
  uint64_t memory_bytes = 0;      // inputs + per-tick hashes + CRC records + keyframes
  uint64_t budget_bytes = 0;      // the bound on memory_bytes while recording (history_budget_bytes)
  uint64_t ticks_dropped = 0;     // oldest ticks dropped from memory to stay within it (since start)
  uint32_t snapshot_interval_ticks = 0;
  uint64_t snapshots_compared = 0;  // this replay so far
  bool journal_open = false;
  uint64_t journal_bytes = 0;
  uint64_t journal_syncs = 0;       // completed fdatasync calls of the journal
  std::string journal_error;        // last journal write / open error, empty if none
};

class ReplaySystem final : public TickHook {
 public:
  // Recording starts off; call set_recording(true). Call loop.set_hook(this) to plug it in.
  // registry and loop must outlive this object. config must be valid (validate_replay_config).
  ReplaySystem(SimLoop& loop, const SnapshotRegistry& registry, ReplayConfig config);
  ~ReplaySystem() override;  // flushes the journal

  HistoryInfo history_info() const;
  ReplayMode mode() const;
  bool recording_enabled() const;
  bool journal_open() const;  // a --journal file is being written (what is acked must be in it)
  const std::optional<DesyncReport>& last_desync() const;
  // Called (sim thread) when a replay detects a desync; the loop is paused and the replay stops.
  void set_desync_callback(std::function<void(const DesyncReport&)> callback);

  // Recording on: history starts (or continues) at the current tick with a keyframe; the
  // journal, if configured, is (re)opened. Off: history is kept, nothing more is recorded.
  Result<ReplayDone> set_recording(bool on);
  // Keyframe of the current state now (Recording, or Replaying at a tick inside history).
  Result<ReplayDone> snapshot_now();
  // World := recorded state at tick (any tick in history: nearest keyframe at or before it,
  // then re-simulation). Mode becomes Replaying, positioned at tick; pause state unchanged.
  Result<ReplayDone> revert(uint64_t tick);
  // revert(from) (default: first tick), then replay recorded inputs until to (default: last
  // tick), where the loop is paused. Respects pause / play / step: ticks run only when the
  // loop ticks. Does not change the pause state (the daemon may call loop.play()).
  Result<ReplayDone> replay(std::optional<uint64_t> from, std::optional<uint64_t> to);
  // Stops replaying at the current tick and continues live from there: history after the
  // current tick is cut; Recording again if recording was on, else Live.
  Result<ReplayDone> takeover();
  // Drops all history and keyframes; recording, if on, restarts at the current tick.
  Result<ReplayDone> clear_history();
  // Writes the whole history as a replay file (FORMAT.md).
  Result<ReplayDone> save(const std::string& path);
  // The replay file of the whole history, in memory (what save() writes); ReplayDone::bytes is its size.
  Result<ReplayDone> serialize(std::vector<uint8_t>& out);
  // Replaces history with the file's; reverts to its first tick in Replaying mode. Warns when
  // the build fingerprint differs; errors (naming the offset) on corrupt / truncated files and
  // when the file's track differs from this server's.
  Result<ReplayDone> load(const std::string& path);
  // load() of a file already read and parsed (off the sim thread): one step on the sim thread.
  // origin names the file in errors.
  Result<ReplayDone> adopt(LoadedRecording loaded, const std::string& origin);
  // Fault injection for the detector's tests: perturb COMPONENT.FIELD right after tick TICK
  // of a replay. nullopt = off.
  Result<ReplayDone> set_fault_injection(std::optional<FaultInjection> fault);
  // Writes pending journal data now (also done every journal_flush_interval_ns).
  void flush_journal();

  // TickHook
  void on_update(SimLoop& loop, TickInputs& live) override;
  void before_tick(SimLoop& loop, TickInputs& tick_inputs) override;
  void after_tick(SimLoop& loop, TickReport& report) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tunesim
