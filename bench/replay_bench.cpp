// tunesim-replay-bench: figures for the replay system on the gym circuit with the default
// tuning and the path follower driving: snapshot + CRC cost, ticks/s while recording with
// snapshots every 100 ticks and every tick, offline verify speed of a 10-minute recording,
// scrub (revert to an arbitrary tick, re-simulating from the keyframe before it), and the
// memory of one hour of recording. Prints figures (or --json); asserts nothing.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <variant>
#include <vector>

#include "sim_server/config/data_path.hpp"
#include "sim_server/config/sim_setup.hpp"
#include "sim_server/config/track_file.hpp"
#include "sim_server/config/tuning_file.hpp"
#include "sim_server/core/clock.hpp"
#include "sim_server/core/sim_loop.hpp"
#include "sim_server/core/world_step.hpp"
#include "sim_server/driver/path_follower.hpp"
#include "sim_server/replay/replay_engine.hpp"
#include "sim_server/replay/replay_file.hpp"
#include "sim_server/replay/replay_system.hpp"
#include "sim_server/replay/world_processors.hpp"
#include "sim_server/tuning/solver.hpp"

using namespace tunesim;
using WallClock = std::chrono::steady_clock;

namespace {

double seconds_since(WallClock::time_point t0) { return std::chrono::duration<double>(WallClock::now() - t0).count(); }
// CPU time of this (single-threaded) process: the figure that does not depend on how busy the
// machine is.
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + double(ts.tv_nsec) * 1e-9;
}

struct Bench {
  const Track& track;
  const PhysicsParams& params;
  const SnapshotRegistry& registry;
  std::string track_toml;
};

// Drives n ticks through a SimLoop with the replay system recording (or not); returns ticks/s.
double record(const Bench& b, uint64_t n, std::optional<uint32_t> interval, const std::string& save_path,
              HistoryInfo* info_out, uint64_t budget_bytes = 64ull << 20, double* cpu_ticks_per_s = nullptr) {
  ManualClock clock;
  SimLoop loop(make_world(b.track, b.params), b.track, clock);
  ReplayConfig cfg;
  cfg.track_name = "gym";
  cfg.track_toml = b.track_toml;
  cfg.snapshot_interval_ticks = interval.value_or(100);
  cfg.keyframe_budget_bytes = budget_bytes;
  ReplaySystem replay(loop, b.registry, cfg);
  loop.set_hook(&replay);
  loop.set_run_mode(RunMode::AsFastAsPossible);
  if (interval)
    if (auto r = replay.set_recording(true); !r) std::cerr << "error: " << r.error().message << "\n";
  std::optional<PathFollower> driver(std::in_place, b.track);
  const auto t0 = WallClock::now();
  const double c0 = cpu_seconds();
  for (uint64_t i = 0; i < n; ++i) {
    TickInputs& live = loop.live_inputs();
    if (i % 10 == 0) live.values = driver->drive(observe(loop.world().car));
    if (driver->lap_completed()) {
      live.events.push_back(InputEvent::ResetCar);
      driver.emplace(b.track);
    }
    clock.advance_ns(1000000);
    loop.update();
  }
  const double s = seconds_since(t0);
  if (cpu_ticks_per_s) *cpu_ticks_per_s = double(n) / (cpu_seconds() - c0);
  if (info_out) *info_out = replay.history_info();
  if (!save_path.empty()) {
    const auto r = replay.save(save_path);
    if (!r.ok()) std::cerr << "error: " << r.error().message << "\n";
  }
  return double(n) / s;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Measure the replay system: snapshot cost, recording ticks/s, verify speed, scrub time, memory of an hour."};
  std::string track_path = default_data_path("tracks/gym.toml"), tuning_path = default_data_path("tunings/default.toml");
  std::string file = "/tmp/tunesim-replay-bench.tsr";
  uint64_t verify_ticks = 600000, hour_ticks = 3600000, rate_ticks = 60000;
  int scrubs = 200;
  bool json = false;
  app.add_option("--track", track_path, "track file")->capture_default_str();
  app.add_option("--tuning", tuning_path, "tuning file")->capture_default_str();
  app.add_option("--file", file, "where the 10-minute recording is saved")->capture_default_str();
  app.add_option("--rate-ticks", rate_ticks, "ticks per recording-rate run")->check(CLI::Range(1000, 100000000))->capture_default_str();
  app.add_option("--verify-ticks", verify_ticks, "length of the verified recording (600000 = 10 min)")->check(CLI::Range(1000, 100000000))->capture_default_str();
  app.add_option("--hour-ticks", hour_ticks, "length of the memory run (3600000 = 1 h; 0 skips)")->check(CLI::Range(0, 100000000))->capture_default_str();
  app.add_option("--scrubs", scrubs, "reverts to arbitrary ticks")->check(CLI::Range(1, 100000))->capture_default_str();
  app.add_flag("--json", json, "print one JSON object");
  CLI11_PARSE(app, argc, argv);

  auto setup_or = load_sim_setup(track_path, tuning_path);
  if (auto* e = setup_or.if_error()) { std::cerr << "error: " << e->message << "\n"; return 2; }
  const SimSetup& setup = *setup_or;
  const Track& track = setup.track;
  const SolveResult& solved = setup.solved;
  SnapshotRegistry registry;
  register_world_processors(registry);
  std::string toml;
  {
    std::ifstream f(track_path);
    toml.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  }
  Bench b{track, solved.physics, registry, toml};
  nlohmann::json j;

  // 1. Snapshot + CRC of a driven world.
  {
    World w = make_world(track, solved.physics);
    PathFollower d(track);
    TickInputs in;
    TickReport rep;
    for (int i = 0; i < 3000; ++i) {
      if (i % 10 == 0) in.values = d.drive(observe(w.car));
      step_world(w, track, in, rep);
    }
    Snapshot s;
    const int n = 20000;
    const auto t0 = WallClock::now();
    const double c0 = cpu_seconds();
    for (int i = 0; i < n; ++i) {
      Snapshot fresh;  // full cost: every component saved and CRC'd
      take_snapshot(registry, w, fresh);
      s = std::move(fresh);
    }
    j["snapshot_us"] = seconds_since(t0) / n * 1e6;
    j["snapshot_cpu_us"] = (cpu_seconds() - c0) / n * 1e6;
    // Per-tick hash while recording: the previous tick's snapshot is reused, so only the
    // components that changed are CRC'd.
    TickInputs in2;
    TickReport rep2;
    double cpu = 0;
    for (int i = 0; i < n; ++i) {
      if (i % 10 == 0) in2.values = d.drive(observe(w.car));
      step_world(w, track, in2, rep2);
      const double c = cpu_seconds();
      take_snapshot(registry, w, s);
      cpu += cpu_seconds() - c;
    }
    j["tick_hash_cpu_us"] = cpu / n * 1e6;
    j["snapshot_bytes"] = s.bytes.size();
  }
  // 2. Ticks/s: no recording, snapshots every 100 ticks, every tick.
  double cpu = 0;
  j["ticks_per_s_not_recording"] = record(b, rate_ticks, std::nullopt, "", nullptr, 64ull << 20, &cpu);
  j["cpu_ticks_per_s_not_recording"] = cpu;
  j["ticks_per_s_snapshots_every_100"] = record(b, rate_ticks, 100, "", nullptr, 64ull << 20, &cpu);
  j["cpu_ticks_per_s_snapshots_every_100"] = cpu;
  j["ticks_per_s_snapshots_every_tick"] = record(b, rate_ticks, 1, "", nullptr, 64ull << 20, &cpu);
  j["cpu_ticks_per_s_snapshots_every_tick"] = cpu;
  // 3. Verify a 10-minute recording (offline, as tunesim-replay does: load + re-simulate).
  HistoryInfo ten{};
  record(b, verify_ticks, 100, file, &ten);
  {
    const auto t0 = WallClock::now();
    auto lr = read_recording(file, registry);
    if (auto* e = lr.if_error()) { std::cerr << "error: " << e->message << "\n"; return 2; }
    const double load_s = seconds_since(t0);
    const auto& rec = lr->recording;
    const auto t1 = WallClock::now();
    const double c1 = cpu_seconds();
    const auto verified = verify_recording(registry, track, rec, {});
    if (auto* e = verified.if_error()) std::cerr << "error: " << e->message << "\n";
    const VerifyResult r = verified.ok() ? *verified : VerifyResult{};
    const double verify_s = seconds_since(t1);
    j["verify_cpu_s"] = cpu_seconds() - c1;
    j["verify_ticks"] = r.ticks_simulated;
    j["verify_ok"] = verified.ok() && r.matched();
    j["verify_snapshots_compared"] = r.snapshots_compared;
    j["verify_load_s"] = load_s;
    j["verify_s"] = verify_s;
    j["verify_real_time_factor"] = double(r.ticks_simulated) * solved.physics.tick_dt_s / (verify_s + load_s);
    j["file_bytes"] = lr->file_bytes;
    j["ten_minutes_memory_bytes"] = ten.memory_bytes;
    j["ten_minutes_keyframes"] = ten.keyframe_count;

    // 4. Scrub: revert to arbitrary ticks of the loaded recording (fixed LCG, reproducible).
    ManualClock clock;
    SimLoop loop(make_world(track, solved.physics), track, clock);
    ReplayConfig cfg;
    cfg.track_name = "gym";
    cfg.track_toml = toml;
    ReplaySystem replay(loop, registry, cfg);
    loop.set_hook(&replay);
    if (auto r = replay.load(file); !r) { std::cerr << "error: " << r.error().message << "\n"; return 2; }
    uint64_t x = 12345;
    std::vector<double> ms, cpu_ms;
    for (int i = 0; i < scrubs; ++i) {
      x = x * 6364136223846793005ull + 1442695040888963407ull;
      const uint64_t tick = (x >> 11) % (rec.history.last_tick() + 1);
      const auto t2 = WallClock::now();
      const double c2 = cpu_seconds();
      const auto o = replay.revert(tick);
      ms.push_back(seconds_since(t2) * 1e3);
      cpu_ms.push_back((cpu_seconds() - c2) * 1e3);
      if (!o.ok()) { std::cerr << "error: " << o.error().message << "\n"; return 2; }
    }
    std::sort(ms.begin(), ms.end());
    j["scrub_ms_median"] = ms[ms.size() / 2];
    j["scrub_ms_p99"] = ms[std::min(ms.size() - 1, ms.size() * 99 / 100)];
    j["scrub_ms_max"] = ms.back();
    std::sort(cpu_ms.begin(), cpu_ms.end());
    j["scrub_cpu_ms_median"] = cpu_ms[cpu_ms.size() / 2];
    j["scrub_cpu_ms_max"] = cpu_ms.back();
  }
  // 5. Memory of one hour of recording (default 64 MiB keyframe budget).
  if (hour_ticks > 0) {
    HistoryInfo hour{};
    const double tps = record(b, hour_ticks, 100, "", &hour);
    j["hour_ticks"] = hour_ticks;
    j["hour_memory_bytes"] = hour.memory_bytes;
    j["hour_memory_mib"] = double(hour.memory_bytes) / (1 << 20);
    j["hour_keyframes"] = hour.keyframe_count;
    j["hour_snapshot_crcs"] = hour.snapshot_count;
    j["hour_record_ticks_per_s"] = tps;
  }
  if (json) {
    std::cout << j.dump(2) << "\n";
  } else {
    for (auto it = j.begin(); it != j.end(); ++it) std::cout << it.key() << ": " << it.value().dump() << "\n";
  }
  return 0;
}
