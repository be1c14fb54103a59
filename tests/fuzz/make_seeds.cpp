// Writes the generated seed corpora of the fuzz harnesses: one valid encoding of every message
// type (with non-empty strings and arrays, so each length field is present), valid inputs,
// requests of every kind and frame requests, and a short replay file and journal recorded from a
// real SimLoop. Generated at build time so the seeds follow the schemas and the snapshot layout.
//   fuzz_make_seeds OUT_DIR SOURCE_DIR   -> OUT_DIR/<harness>/<name>
#include <algorithm>
#include <filesystem>
#include <iterator>
#include <fstream>
#include <iostream>
#include <string>
#include <variant>
#include <vector>

#include <tunesim/events_t.hpp>
#include <tunesim/frame_request_t.hpp>
#include <tunesim/frame_t.hpp>
#include <tunesim/input_ack_t.hpp>
#include <tunesim/input_t.hpp>
#include <tunesim/reply_t.hpp>
#include <tunesim/request_t.hpp>
#include <tunesim/state_t.hpp>
#include <tunesim/status_t.hpp>
#include <tunesim/tuning_t.hpp>

#include "sim_server/config/track_file.hpp"
#include "sim_server/config/tuning_file.hpp"
#include "sim_server/core/clock.hpp"
#include "sim_server/core/sim_loop.hpp"
#include "sim_server/core/world_step.hpp"
#include "sim_server/replay/replay_system.hpp"
#include "sim_server/replay/world_processors.hpp"
#include "sim_server/transport/lcm_codec.hpp"
#include "sim_server/tuning/solver.hpp"

namespace fs = std::filesystem;
using namespace tunesim;

namespace {

fs::path g_out;

void write(const std::string& harness, const std::string& name, const std::vector<uint8_t>& bytes) {
  fs::create_directories(g_out / harness);
  std::ofstream f(g_out / harness / name, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}
template <class T>
void message(const std::string& harness, const std::string& name, const T& m) {
  write(harness, name, transport::encode_message(m));
}

input_t make_input(int64_t seq, int8_t mask, std::vector<int8_t> events) {
  input_t in{};
  in.client_id = "seed-client";
  in.seq = seq;
  in.value_mask = mask;
  in.throttle = 0.5;
  in.brake = 0.1;
  in.steer = -0.25;
  in.handbrake = 0;
  in.events = std::move(events);
  in.event_count = static_cast<int32_t>(in.events.size());
  return in;
}

request_t make_request(int32_t kind) {
  request_t r{};
  r.client_id = "seed-client";
  r.request_id = kind;
  r.kind = kind;
  r.count = 10;
  r.mode = 1;
  r.factor = 2.0;
  r.tick = 5;
  r.from_tick = 0;
  r.to_tick = 20;
  if (kind == request_t::SET_TUNING_VALUES) r.text = "suspension.damping_factor=0.7";
  if (kind == request_t::SAVE || kind == request_t::LOAD) r.text = "session.tsr";
  if (kind == request_t::SET_TUNING) r.text = "[suspension]\ndamping_factor = 0.5\n";
  if (kind == request_t::RUN_MANOEUVRE) r.text = "settle";
  return r;
}

void messages() {
  for (int i = 0; i < 3; ++i) {
    const input_t in = i == 0 ? make_input(1, 0x0f, {1, 2, 3, 4}) : make_input(7 + i, static_cast<int8_t>(i), {});
    message("messages", "input_" + std::to_string(i), in);
    message("input_handling", "input_" + std::to_string(i), in);
  }
  for (int32_t k = request_t::PAUSE; k <= request_t::RUN_MANOEUVRE; ++k) {
    const request_t r = make_request(k);
    message("request_handling", "request_" + std::to_string(k), r);
    if (k == request_t::STEP || k == request_t::SET_TUNING_VALUES) message("messages", "request_" + std::to_string(k), r);
  }
  for (int8_t cam = 0; cam < 4; ++cam) {
    frame_request_t f{};
    f.client_id = "seed-client";
    f.request_id = cam;
    f.width = 64;
    f.height = 48;
    f.camera = cam;
    f.format = cam % 2;
    f.orbit_angle_rad = 0.5;
    f.eye_m[0] = 5;
    f.target_m[2] = 1;
    f.hud = true;
    f.legend = cam % 2 == 1;
    f.camera_distance_m = cam == 1 ? 14.0 : 0.0;  // 0 = the camera's default
    f.camera_height_m = cam == 0 ? 2.0 : 0.0;
    message("frame_request_handling", "frame_request_" + std::to_string(cam), f);
    if (cam == 3) message("messages", "frame_request", f);
  }
  state_t s{};
  s.tick = 42;
  s.tick_dt_s = 0.001;
  s.orientation_wxyz[0] = 1;
  message("messages", "state", s);
  status_t st{};
  st.instance = "sim";
  st.transport = "lcm";
  st.endpoint = "udpm://239.255.76.67:7667?ttl=0";
  st.build = "seed";
  st.reasons = {"malformed.INPUT", "stale_input"};
  st.reason_counts = {3, 4};
  st.reason_count = 2;
  st.client_ids = {"a", "b"};
  st.client_count = 2;
  st.replay_json = "{}";
  message("messages", "status", st);
  events_t ev{};
  ev.tick = 9;
  ev.events.resize(2);
  ev.events[0].kind = 1;
  ev.events[0].name = "GEAR_SHIFT";
  ev.events[0].text = "";
  ev.events[1].kind = 20;
  ev.events[1].name = "DESYNC";
  ev.events[1].text = "{\"tick\":3}";
  ev.count = 2;
  message("messages", "events", ev);
  input_ack_t ack{};
  ack.client_id = "seed-client";
  ack.seq = 3;
  ack.error = "input_t.throttle = 1.5 out of range [0, 1]";
  message("messages", "input_ack", ack);
  reply_t rep{};
  rep.client_id = "seed-client";
  rep.request_id = 1;
  rep.ok = true;
  rep.error = "";
  rep.payload_json = "{}";
  message("messages", "reply", rep);
  tuning_t tu{};
  tu.revision = 1;
  tu.source = "data/tunings/default.toml";
  tu.designer_toml = "[suspension]\n";
  tu.derived_json = "{}";
  message("messages", "tuning", tu);
  frame_t fr{};
  fr.client_id = "seed-client";
  fr.ok = true;
  fr.error = "";
  fr.data = {1, 2, 3, 4, 5, 6, 7, 8};
  fr.size = 8;
  message("messages", "frame", fr);
}

std::vector<uint8_t> read_bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

// 160 ticks with a few inputs, events and a retune, saved as a replay file and as a journal.
// On the flat track: the header's track is built on every execution, and the gym circuit's
// 0.25 m edge sampling made that 6 ms per input (track TOML has its own harness).
// The DDS sample codec's inputs: a mode byte, then (mode >= 0x80) 8 mutation bytes, then the
// LCM bytes of a message (fuzz_dds_sample_codec.cpp). Every message seed, in both modes.
void dds_sample_codec() {
  std::vector<fs::path> seeds;
  for (const auto& e : fs::directory_iterator(g_out / "messages")) seeds.push_back(e.path());
  std::sort(seeds.begin(), seeds.end());
  for (const auto& p : seeds) {
    std::ifstream f(p, std::ios::binary);
    const std::vector<uint8_t> lcm((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    std::vector<uint8_t> plain{0x00};
    plain.insert(plain.end(), lcm.begin(), lcm.end());
    write("dds_sample_codec", p.filename().string(), plain);
    std::vector<uint8_t> mutated{0x80, 0x01, 0xff, 0x7f, 0x00, 0x03, 0x9c, 0x65, 0x01};
    mutated.insert(mutated.end(), lcm.begin(), lcm.end());
    write("dds_sample_codec", p.filename().string() + "_mutated", mutated);
  }
}

int recordings(const fs::path& source_dir) {
  const std::string track_path = (source_dir / "data/tracks/flat.toml").string();
  std::ifstream tf(track_path);
  const std::string track_toml((std::istreambuf_iterator<char>(tf)), std::istreambuf_iterator<char>());
  auto track = parse_track_toml(track_toml, track_path);
  auto designer = load_tuning_file((source_dir / "data/tunings/default.toml").string());
  if (!track.ok() || !designer.ok()) {
    std::cerr << "fuzz_make_seeds: data/tracks/flat.toml or data/tunings/default.toml does not load\n";
    return 1;
  }
  const SolveResult solved = solve(*designer);
  if (!solved.ok) return 1;
  SnapshotRegistry registry;
  register_world_processors(registry);
  const fs::path journal = g_out / "seed.tsj";
  const fs::path saved = g_out / "seed.tsr";
  fs::remove(journal);
  fs::remove(saved);
  {
    ManualClock clock;
    SimLoop loop(make_world(*track, solved.physics), *track, clock);
    ReplayConfig cfg;
    cfg.snapshot_interval_ticks = 50;  // a few snapshot CRCs, one keyframe: small, fast seeds
    cfg.journal_path = journal.string();
    cfg.journal_keyframe_every_snapshots = 1000;
    cfg.save_keyframe_every_snapshots = 1000;
    cfg.track_name = "flat";
    cfg.track_toml = track_toml;
    ReplaySystem replay(loop, registry, cfg);
    loop.set_hook(&replay);
    loop.set_run_mode(RunMode::AsFastAsPossible);
    if (!replay.set_recording(true).ok()) return 1;
    for (int i = 0; i < 160; ++i) {
      TickInputs& live = loop.live_inputs();
      live.values.throttle = i < 80 ? 0.8 : 0.0;
      live.values.brake = i < 80 ? 0.0 : 0.6;
      live.values.steer = 0.1;
      if (i == 20) live.events.push_back(InputEvent::ShiftUp);
      if (i == 120) {
        PhysicsParams p = loop.world().params;
        p.tyre.friction_coefficient = 0.9;
        live.tuning = p;
      }
      clock.advance_ns(1000000);
      loop.update();
    }
    if (!replay.save(saved.string()).ok()) return 1;
  }
  write("replay_file", "saved.tsr", read_bytes(saved));
  write("replay_file", "journal.tsj", read_bytes(journal));
  fs::remove(journal);
  fs::remove(saved);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: fuzz_make_seeds OUT_DIR SOURCE_DIR\n";
    return 2;
  }
  g_out = argv[1];
  fs::create_directories(g_out);
  messages();
  dds_sample_codec();
  return recordings(argv[2]);
}
