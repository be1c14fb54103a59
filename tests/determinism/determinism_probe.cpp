// tunesim-determinism-probe: the golden drive and recording checks that pin the sim path's
// results across compilers, CPUs (FMA or not) and architectures (x86-64, aarch64 under qemu).
//
//   drive  [--record FILE]           run the golden drive; print its state hash and snapshot CRCs
//   check  GOLDEN [--update]         run the golden drive and compare with (or rewrite) GOLDEN
//   verify FILE                      re-simulate a recording (probe, daemon, journal), check every
//                                    recorded CRC; print the final state hash and the CRCs
//
// The report (stdout) is plain lines, `key value...`; lines starting with '#' describe the build
// and are not compared. Two builds agree when their reports are equal byte for byte.
// Exit status: 0 ok, 1 mismatch (golden or recorded CRC), 2 usage or file error.
//
// The golden drive: 60 s of the gym circuit at 1 kHz through the real SimLoop and ReplaySystem
// (recording, a snapshot CRC every 1000 ticks). Inputs: the path follower plus perturbations from
// a seeded xorshift64 (steer offset, throttle scale, brake pulses, held 50..300 ticks each);
// on the back straight the car is steered right into the wall (a blocker hit), then brakes and
// is reset to the start; at 30 s a designer retune (damping factor, friction) goes through the
// tuning solver; at 45 s a manual gearbox spell. The state hash is FNV-1a 64 over the final
// snapshot of every registered component.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "sim_server/config/track_file.hpp"
#include "sim_server/core/clock.hpp"
#include "sim_server/core/det_math.hpp"
#include "sim_server/core/sim_loop.hpp"
#include "sim_server/driver/path_follower.hpp"
#include "sim_server/replay/replay_engine.hpp"
#include "sim_server/replay/replay_file.hpp"
#include "sim_server/replay/replay_system.hpp"
#include "sim_server/replay/snapshot.hpp"
#include "sim_server/replay/world_processors.hpp"
#include "sim_server/tuning/solver.hpp"

using namespace tunesim;

namespace {

constexpr uint64_t kDriveTicks = 60000;
constexpr uint64_t kSeed = 20261216;
constexpr uint32_t kSnapshotIntervalTicks = 1000;
constexpr uint64_t kRetuneTick = 30000;
constexpr uint64_t kManualGearboxTick = 45000;
constexpr double kWallApproachFromM = 350.0;  // back straight: the wall is at v = -7.5 m, u 345..480
constexpr double kWallApproachToM = 470.0;

const char* const kGoldenHeader =
    "# Golden determinism pin: state hash and snapshot CRCs of the 60 s gym drive of\n"
    "# tests/determinism/determinism_probe.cpp. ctest (determinism.golden) and the cross-architecture\n"
    "# check (tests/determinism/cross_check.sh) compare every build with it.\n"
    "# Any change to the sim path's results changes it. Regenerate on purpose only, and say why in the\n"
    "# commit message:\n"
    "#   cmake --build build --target tunesim-determinism-probe &&\n"
    "#     build/bin/tunesim-determinism-probe check tests/golden/gym_drive.golden --update\n";

std::string hex64(uint64_t v) {
  char b[24];
  std::snprintf(b, sizeof b, "%016" PRIx64, v);
  return b;
}
std::string hex32(uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "%08" PRIx32, v);
  return b;
}

uint64_t fnv1a64(const std::vector<uint8_t>& bytes) {
  uint64_t h = 1469598103934665603ULL;
  for (uint8_t b : bytes) h = (h ^ b) * 1099511628211ULL;
  return h;
}

uint64_t state_hash(const SnapshotRegistry& registry, const World& world) {
  Snapshot s;
  take_snapshot(registry, world, s);
  return fnv1a64(s.bytes);
}

std::string build_comment() {
  const unsigned one = 1;
  const bool little = *reinterpret_cast<const unsigned char*>(&one) == 1;
  return std::string("# build: ") + build_fingerprint() + "\n# math: " + det::kMathSource +
         (little ? "" : " (big-endian)") + "\n";
}

// The compared part of a report: final tick, state hash, every snapshot CRC.
std::string report_body(uint64_t tick, uint64_t hash, const std::vector<SnapshotCrc>& crcs, int blocker_hits) {
  std::ostringstream o;
  o << "ticks " << tick << "\n";
  o << "state_hash " << hex64(hash) << "\n";
  if (blocker_hits >= 0) o << "blocker_hits " << blocker_hits << "\n";
  o << "snapshot_crcs " << crcs.size() << "\n";
  for (const auto& c : crcs) {
    o << "crc " << c.tick << " " << hex32(c.whole);
    for (uint32_t comp : c.components) o << " " << hex32(comp);
    o << "\n";
  }
  return o.str();
}

// Seeded input perturbation: xorshift64, a new draw every 50..300 ticks.
struct Perturbation {
  uint64_t state = kSeed;
  int hold = 0;
  double steer_offset = 0, throttle_scale = 1, brake = 0;
  double next01() {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return double(state >> 11) / 9007199254740992.0;
  }
  void advance() {
    if (hold-- > 0) return;
    hold = 50 + int(next01() * 250);
    steer_offset = 0.2 * next01() - 0.1;
    throttle_scale = 0.7 + 0.3 * next01();
    brake = next01() < 0.1 ? 0.3 + 0.5 * next01() : 0;
  }
};

// Counts blocker hits from the tick reports.
struct HitCounter final : TickPublisher {
  int hits = 0;
  void on_tick(const SimLoop&, const TickInputs&, const TickReport& report) override {
    for (const auto& e : report.events)
      if (e.kind == SimEventKind::BlockerHit) ++hits;
  }
};

struct DriveResult {
  std::string error;
  std::string body;                 // report_body
  std::vector<uint8_t> recording;   // the replay file's bytes
};

std::optional<PhysicsParams> solved(const DesignerParams& d, std::string& error) {
  const SolveResult r = solve(d, kDefaultTickDtS, false);
  if (!r.ok) {
    error = "the designer parameters of the golden drive do not solve" +
            (r.errors.empty() ? std::string() : ": " + r.errors[0].message);
    return std::nullopt;
  }
  return r.physics;
}

DriveResult golden_drive(const std::string& track_path) {
  DriveResult out;
  std::ifstream f(track_path, std::ios::binary);
  const std::string track_toml((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  auto track_or = parse_track_toml(track_toml, track_path);
  if (auto* e = track_or.if_error()) return {e->message, {}, {}};
  const Track& track = *track_or;

  DesignerParams designer = default_designer_params();
  auto params = solved(designer, out.error);
  if (!params) return out;
  designer.suspension.damping_factor = 0.7;
  designer.tyre.friction_coefficient = 0.95;
  auto retuned = solved(designer, out.error);
  if (!retuned) return out;

  SnapshotRegistry registry;
  register_world_processors(registry);
  ReplayConfig cfg;
  cfg.snapshot_interval_ticks = kSnapshotIntervalTicks;
  cfg.track_name = "gym";
  cfg.track_toml = track_toml;
  ManualClock clock;
  SimLoop loop(make_world(track, *params), track, clock);
  ReplaySystem replay(loop, registry, cfg);
  HitCounter hits;
  loop.set_hook(&replay);
  loop.add_publisher(&hits);
  loop.set_run_mode(RunMode::AsFastAsPossible);
  if (auto o = replay.set_recording(true); !o.ok()) return {o.error().message, {}, {}};

  std::optional<PathFollower> driver(std::in_place, track);
  Perturbation noise;
  InputValues base;
  bool wall_done = false;
  uint64_t reset_at = 0;
  while (loop.world().tick < kDriveTicks) {
    const uint64_t next = loop.world().tick + 1;
    TickInputs& live = loop.live_inputs();
    if (next % 10 == 1) base = driver->drive(observe(loop.world().car));
    noise.advance();
    InputValues v = base;
    v.steer = std::clamp(v.steer + noise.steer_offset, -1.0, 1.0);
    v.throttle *= noise.throttle_scale;
    if (noise.brake > 0) {
      v.throttle = 0;
      v.brake = std::max(v.brake, noise.brake);
    }
    const double u = driver->progress_m();
    if (!wall_done && hits.hits == 0 && u > kWallApproachFromM && u < kWallApproachToM) {
      v = InputValues{.throttle = 0.5, .brake = 0, .steer = -0.6, .handbrake = 0};  // hard right, into the wall
    } else if (!wall_done && hits.hits > 0) {
      wall_done = true;
      reset_at = next + 1500;
    }
    if (wall_done && next < reset_at) v = InputValues{.throttle = 0, .brake = 1, .steer = 0, .handbrake = 0};
    if (next == reset_at) {
      live.events.push_back(InputEvent::ResetCar);
      driver.emplace(track);
    }
    if (next == kRetuneTick) live.tuning = *retuned;
    if (next == kManualGearboxTick) live.events.push_back(InputEvent::ToggleAutoGearbox);
    if (next == kManualGearboxTick + 400) live.events.push_back(InputEvent::ShiftDown);
    if (next == kManualGearboxTick + 1500) live.events.push_back(InputEvent::ToggleAutoGearbox);
    live.values = v;
    clock.advance_ns(1000000);
    loop.update();
  }
  if (hits.hits == 0) return {"the golden drive never hit a blocker: adjust its wall approach", {}, {}};

  if (auto o = replay.serialize(out.recording); !o.ok()) return {o.error().message, {}, {}};
  auto parsed = parse_recording(out.recording, "golden drive", registry);
  if (auto* e = parsed.if_error()) return {e->message, {}, {}};
  const auto& crcs = parsed->recording.history.snapshot_crcs();
  out.body = report_body(loop.world().tick, state_hash(registry, loop.world()), crcs, hits.hits);
  return out;
}

std::string strip_comments(const std::string& text) {
  std::istringstream in(text);
  std::string line, out;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#') out += line + "\n";
  return out;
}

// First line where two reports differ, for the error message.
std::string first_difference(const std::string& want, const std::string& got) {
  std::istringstream a(want), b(got);
  std::string la, lb;
  for (int n = 1;; ++n) {
    const bool ha = bool(std::getline(a, la)), hb = bool(std::getline(b, lb));
    if (!ha && !hb) return "";
    if (!ha || !hb || la != lb)
      return "first difference at data line " + std::to_string(n) + ": golden '" + (ha ? la : "<end>") +
             "', this build '" + (hb ? lb : "<end>") + "'";
  }
}

int verify_file(const std::string& path) {
  SnapshotRegistry registry;
  register_world_processors(registry);
  auto loaded = read_recording(path, registry);
  if (auto* e = loaded.if_error()) {
    std::cerr << "error: " << e->message << "\n";
    return 2;
  }
  const Recording& rec = loaded->recording;
  auto track_or = parse_track_toml(rec.header.track_toml, path + " (track '" + rec.header.track_name + "')");
  if (auto* e = track_or.if_error()) {
    std::cerr << "error: " << e->message << "\n";
    return 2;
  }
  const Track& track = *track_or;
  const auto verified = verify_recording(registry, track, rec, {});
  if (auto* e = verified.if_error()) {
    std::cerr << "error: " << e->message << "\n";
    return 2;
  }
  const VerifyResult& r = *verified;
  if (r.desync) {
    std::cerr << "desync: " << r.desync->summary() << "\n";
    return 1;
  }
  World world = make_world(track, PhysicsParams{});
  if (auto e = seek(registry, track, rec, rec.history.last_tick(), world); !e) {
    std::cerr << "error: " << e.error().message << "\n";
    return 2;
  }
  std::cout << build_comment() << "# recorded by: " << rec.header.build_fingerprint << "\n"
            << "verified " << r.snapshots_compared << " snapshot CRCs over " << r.ticks_simulated << " ticks\n"
            << report_body(world.tick, state_hash(registry, world), rec.history.snapshot_crcs(), -1);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tunesim-determinism-probe: the golden drive and recording checks of the determinism tests"};
  app.require_subcommand(1);
  std::string track_path = std::string(TUNESIM_SOURCE_DIR) + "/data/tracks/gym.toml";
  app.add_option("--track", track_path, "the gym circuit's track file")->capture_default_str();
  std::string record, golden, file;
  bool update = false;
  auto* drive = app.add_subcommand("drive", "run the golden drive and print its report");
  drive->add_option("--record", record, "also write the drive's replay file here");
  auto* check = app.add_subcommand("check", "run the golden drive and compare with GOLDEN");
  check->add_option("golden", golden, "the golden file (tests/golden/gym_drive.golden)")->required();
  check->add_flag("--update", update, "rewrite GOLDEN with this build's report (an intended change)");
  auto* verify = app.add_subcommand("verify", "re-simulate FILE, check every recorded CRC, print the report");
  verify->add_option("file", file, "replay file or journal")->required();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  if (verify->parsed()) return verify_file(file);

  const DriveResult d = golden_drive(track_path);
  if (!d.error.empty()) {
    std::cerr << "error: " << d.error << "\n";
    return 2;
  }
  if (!record.empty()) {
    std::ofstream out(record, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(d.recording.data()), std::streamsize(d.recording.size()));
    if (!out.flush()) {
      std::cerr << "error: cannot write " << record << "\n";
      return 2;
    }
  }
  if (drive->parsed()) {
    std::cout << build_comment() << d.body;
    return 0;
  }
  if (update) {
    std::ofstream out(golden, std::ios::trunc);
    SnapshotRegistry registry;
    register_world_processors(registry);
    out << kGoldenHeader << "# crc lines: tick, CRC-32 of the whole state, then one per component:";
    for (size_t i = 0; i < registry.size(); ++i) out << " " << registry.at(i).name();
    out << "\n" << build_comment() << d.body;
    if (!out.flush()) {
      std::cerr << "error: cannot write " << golden << "\n";
      return 2;
    }
    std::cout << "updated " << golden << "\n";
    return 0;
  }
  std::ifstream in(golden);
  if (!in) {
    std::cerr << "error: cannot read " << golden << " (create it with: check " << golden << " --update)\n";
    return 2;
  }
  std::stringstream text;
  text << in.rdbuf();
  const std::string want = strip_comments(text.str());
  if (want == d.body) {
    std::cout << "golden drive matches " << golden << "\n";
    return 0;
  }
  std::cerr << "golden drive differs from " << golden << ": " << first_difference(want, d.body) << "\n"
            << "If the sim path changed on purpose: tunesim-determinism-probe check " << golden
            << " --update, and say why in the commit message.\n";
  return 1;
}
