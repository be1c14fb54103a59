#pragma once
// Shared fixture pieces for the replay tests: the gym track and default tuning, a scripted
// session (path follower, gear events, retunes, a reset) run through the real SimLoop with a
// ManualClock, and helpers to read files and run processes.
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include <gtest/gtest.h>

#include "sim_server/config/track_file.hpp"
#include "sim_server/config/tuning_file.hpp"
#include "sim_server/core/clock.hpp"
#include "sim_server/core/sim_loop.hpp"
#include "sim_server/core/world_step.hpp"
#include "sim_server/driver/path_follower.hpp"
#include "sim_server/replay/replay_system.hpp"
#include "sim_server/replay/snapshot.hpp"
#include "sim_server/replay/world_processors.hpp"
#include "sim_server/tuning/solver.hpp"
#include "tests/support/child_process.hpp"

namespace tunesim::test {

inline std::string read_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}
inline std::vector<uint8_t> read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}
inline void write_bytes(const std::string& path, const std::vector<uint8_t>& b) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}
inline std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "tunesim_replay_" + std::to_string(::getpid()) + "_" + name;
}

// The default tuning file, solved (fails the test run loudly if it does not solve).
inline PhysicsParams default_physics() {
  const std::string path = std::string(TUNESIM_SOURCE_DIR) + "/data/tunings/default.toml";
  auto designer = load_tuning_file(path);
  if (!designer.ok()) throw std::runtime_error(path + " does not load");
  const SolveResult solved = solve(*designer);
  if (!solved.ok) throw std::runtime_error(path + " does not solve");
  return solved.physics;
}

struct Env {
  std::string track_path = std::string(TUNESIM_SOURCE_DIR) + "/data/tracks/gym.toml";
  std::string track_toml = read_text(track_path);
  Track track = *parse_track_toml(track_toml, track_path);
  PhysicsParams params = default_physics();
  SnapshotRegistry registry;
  Env() { register_world_processors(registry); }
  static Env& get() {
    static Env env;
    return env;
  }
};

inline ReplayConfig default_config() {
  ReplayConfig c;
  c.track_name = "gym";
  c.track_toml = Env::get().track_toml;
  return c;
}

// A running SimLoop (as fast as possible, manual clock) with the replay system as its hook.
struct Session {
  Env& env = Env::get();
  ManualClock clock;
  SimLoop loop;
  ReplaySystem replay;
  std::optional<PathFollower> driver;

  explicit Session(ReplayConfig cfg = default_config())
      : loop(make_world(Env::get().track, Env::get().params), Env::get().track, clock),
        replay(loop, Env::get().registry, std::move(cfg)) {
    loop.set_hook(&replay);
    loop.set_run_mode(RunMode::AsFastAsPossible);
    driver.emplace(env.track);
  }

  // The scripted live input of the tick about to run (next = world.tick + 1): path follower,
  // gearbox events, two retunes, a car reset.
  void script_inputs() {
    const uint64_t next = loop.world().tick + 1;
    TickInputs& live = loop.live_inputs();
    if (next % 10 == 1) live.values = driver->drive(observe(loop.world().car));
    if (next == 5000) live.events.push_back(InputEvent::ToggleAutoGearbox);
    if (next == 5300) live.events.push_back(InputEvent::ShiftDown);
    if (next == 6100) live.events.push_back(InputEvent::ToggleAutoGearbox);
    if (next == 20000 || next == 45000) {
      PhysicsParams p = loop.world().params;
      p.tyre.friction_coefficient = next == 20000 ? 0.95 : env.params.tyre.friction_coefficient;
      live.tuning = p;
    }
    if (next == 35000) {
      live.events.push_back(InputEvent::ResetCar);
      driver.emplace(env.track);
    }
  }
  // Runs n scripted ticks (each update ticks once; the clock moves 1 ms per update).
  void drive(uint64_t n) {
    for (uint64_t i = 0; i < n; ++i) {
      script_inputs();
      clock.advance_ns(1000000);
      loop.update();
    }
  }
  // Updates until the loop has simulated n ticks or stopped ticking (paused).
  uint64_t run_ticks(uint64_t n) {
    uint64_t done = 0;
    for (uint64_t i = 0; i < n + 10 && done < n; ++i) {
      clock.advance_ns(1000000);
      done += loop.update();
    }
    return done;
  }
  Snapshot snapshot() const {
    Snapshot s;
    take_snapshot(env.registry, loop.world(), s);
    return s;
  }
};

// Runs argv (no shell), returns (exit status, stdout); stdout and stderr together with merge_stderr.
inline std::pair<int, std::string> run_command(const std::vector<std::string>& argv, bool merge_stderr = false) {
  RunOptions o;
  o.merge_stderr = merge_stderr;
  const ProcessResult r = run_process(argv, o);
  return {r.exit_code, r.out + r.error};
}

}  // namespace tunesim::test
