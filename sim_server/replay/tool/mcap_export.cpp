#include "sim_server/replay/tool/mcap_export.hpp"

#include <CLI/CLI.hpp>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <variant>

#include <tunesim/events_t.hpp>
#include <tunesim/input_t.hpp>
#include <tunesim/state_t.hpp>
#include <tunesim/tuning_t.hpp>

#include "clients/mcap/mcap_log.hpp"
#include "msgs/channels.hpp"
#include "sim_server/app/state_message.hpp"
#include "sim_server/app/tuning_service.hpp"
#include "sim_server/config/track_file.hpp"
#include "sim_server/core/clock.hpp"
#include "sim_server/core/sim_loop.hpp"
#include "sim_server/render/renderer.hpp"
#include "sim_server/replay/replay_engine.hpp"
#include "sim_server/replay/replay_file.hpp"
#include "sim_server/replay/world_processors.hpp"

namespace tunesim::replay_tool {

using json = nlohmann::json;

namespace {

constexpr double kMaxRateHz = 1000;

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

Result<void> check_rate(const char* field, double hz) {
  if (std::isfinite(hz) && hz > 0 && hz <= kMaxRateHz) return {};
  const std::string range = "(0, " + num(kMaxRateHz) + "] Hz";
  return Error{std::string(field) + " = " + num(hz) + " is not allowed: must be in " + range, field, num(hz), range};
}

// Ticks between two messages at rate_hz: round(1 / (dt * rate)), at least 1 (the daemon's rule).
uint64_t every_ticks(double tick_dt_s, double rate_hz) {
  const long n = std::lround(1.0 / (tick_dt_s * rate_hz));
  return n < 1 ? 1 : static_cast<uint64_t>(n);
}

Result<FrameParams> frame_params(const ExportOptions& o) {
  FrameParams p;
  if (o.camera == "chase") p.camera = CameraKind::Chase;
  else if (o.camera == "orbit") p.camera = CameraKind::Orbit;
  else if (o.camera == "top" || o.camera == "top-down") p.camera = CameraKind::TopDown;
  else return Error{"camera = '" + o.camera + "' is not one of chase, orbit, top", "camera", o.camera, "chase, orbit, top"};
  int w = 0, h = 0;
  char tail = 0;
  if (std::sscanf(o.size.c_str(), "%dx%d%c", &w, &h, &tail) != 2)
    return Error{"size = '" + o.size + "' is not WIDTHxHEIGHT", "size", o.size, "WIDTHxHEIGHT"};
  p.width = w;
  p.height = h;
  p.format = FrameFormat::Png;
  if (auto v = validate_frame_params(p); auto* e = v.if_error())
    return Error{"size = '" + o.size + "': " + e->message, "size", o.size, e->range};
  return p;
}

template <class T>
std::vector<uint8_t> encode(const T& msg) {
  std::vector<uint8_t> b(static_cast<size_t>(msg.getEncodedSize()));
  msg.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

int fail(bool as_json, const std::string& message, int code = 2) {
  if (as_json) std::cout << json{{"ok", false}, {"error", message}}.dump(2, ' ', false, json::error_handler_t::replace) << "\n";
  else std::cerr << "error: " << message << "\n";
  return code;
}

// Bit patterns differ (as the recorder compares input values).
bool changed(double a, double b) { return std::bit_cast<uint64_t>(a) != std::bit_cast<uint64_t>(b); }

}  // namespace

CLI::App* add_export_command(CLI::App& app, ExportOptions& o) {
  auto* c = app.add_subcommand("export",
                               "re-simulate FILE and write an MCAP file (JSON + JSON Schema channels) for Foxglove / PlotJuggler");
  c->add_option("file", o.input, "replay file or journal")->required();
  c->add_option("-o,--output", o.output, "the MCAP file to write")->required();
  c->add_flag("--overwrite", o.overwrite, "replace OUT if it exists");
  c->add_option("--state-rate", o.state_rate_hz, "STATE messages per simulated second, (0, 1000] Hz")->capture_default_str();
  c->add_option("--instance", o.instance, "topic prefix TUNESIM/<instance>/ (as on the bus)")->capture_default_str();
  c->add_flag("--frames", o.frames, "also render frames (foxglove.CompressedImage, PNG) on TUNESIM/<instance>/FRAME");
  c->add_option("--camera", o.camera, "frames: chase, orbit or top")->capture_default_str();
  c->add_option("--size", o.size, "frames: WIDTHxHEIGHT, [16, 1920] x [16, 1080]")->capture_default_str();
  c->add_option("--frame-rate", o.frame_rate_hz, "frames per simulated second, (0, 1000] Hz")->capture_default_str();
  c->add_flag("--json", o.json, "print the summary as JSON");
  return c;
}

int run_export(const ExportOptions& o) {
  if (auto r = check_rate("state-rate", o.state_rate_hz); auto* e = r.if_error()) return fail(o.json, e->message);
  std::optional<FrameParams> fparams;
  if (o.frames) {
    if (auto r = check_rate("frame-rate", o.frame_rate_hz); auto* e = r.if_error()) return fail(o.json, e->message);
    auto asked = frame_params(o);
    if (auto* e = asked.if_error()) return fail(o.json, e->message);
    fparams = *asked;
  }

  SnapshotRegistry registry;
  register_world_processors(registry);
  auto loaded = read_recording(o.input, registry);
  if (auto* e = loaded.if_error()) return fail(o.json, e->message);
  const LoadedRecording& lr = *loaded;
  for (const auto& w : lr.warnings) std::cerr << "warning: " << w << "\n";
  const Recording& rec = lr.recording;
  const History& h = rec.history;
  if (!h.active()) return fail(o.json, o.input + ": history is empty");
  auto track_or = parse_track_toml(rec.header.track_toml, o.input + " (track '" + rec.header.track_name + "')");
  if (auto* e = track_or.if_error()) return fail(o.json, e->message);
  const Track& track = *track_or;
  const double dt = rec.header.tick_dt_s;

  // The world lives in a SimLoop (never run) so STATE is built by the daemon's own fill_state.
  ManualClock clock;
  SimLoop loop(World{}, track, clock);
  World& w = loop.mutable_world();
  if (auto e = seek(registry, track, rec, h.first_tick(), w); !e) return fail(o.json, o.input + ": " + e.error().message);

  std::unique_ptr<Renderer> renderer;
  if (fparams) {
    renderer = std::make_unique<Renderer>();
    if (auto r = renderer->init(); auto* e = r.if_error()) return fail(o.json, "frames: " + e->message);
    renderer->set_scene(build_scene_geometry(track));
  }

  mcap_log::McapLog log;
  if (auto r = log.open("output", o.output, o.overwrite); auto* e = r.if_error()) return fail(o.json, e->message);
  const auto topic = [&](const char* name) { return channels::name(o.instance, name); };
  const int ch_state = log.lcm_channel(topic("STATE"), "tunesim.state_t");
  const int ch_input = log.lcm_channel(topic("INPUT"), "tunesim.input_t");
  const int ch_events = log.lcm_channel(topic("EVENTS"), "tunesim.events_t");
  const int ch_tuning = log.lcm_channel(topic("TUNING"), "tunesim.tuning_t");
  const int ch_frame = fparams ? log.image_channel(topic("FRAME")) : -1;
  const uint64_t state_every = every_ticks(dt, o.state_rate_hz);
  const uint64_t frame_every = fparams ? every_ticks(dt, o.frame_rate_hz) : 0;
  log.metadata("tunesim", {{"source", o.input},
                           {"track", rec.header.track_name},
                           {"tick_dt_s", num(dt)},
                           {"first_tick", std::to_string(h.first_tick())},
                           {"last_tick", std::to_string(h.last_tick())},
                           {"state_every_ticks", std::to_string(state_every)},
                           {"recorded_by", rec.header.build_fingerprint},
                           {"exported_by", build_fingerprint()}});

  std::string error;
  const auto check = [&error](std::string e) {
    if (error.empty() && !e.empty()) error = std::move(e);
  };
  int64_t revision = 0;
  const auto put_tuning = [&](uint64_t tick) {
    tunesim::tuning_t t{};
    t.revision = revision;
    t.applied_tick = static_cast<int64_t>(tick);
    t.source = revision == 0 ? "replay file " + o.input + " (start)" : "replay file " + o.input + " (recorded retune)";
    t.designer_toml = "";  // replay files hold physics parameters, not designer ones
    t.derived_json = app::physics_params_json(w.params, {}, false);
    const auto b = encode(t);
    check(log.write_lcm(ch_tuning, b.data(), b.size(), mcap_log::sim_time_ns(tick, dt)).message());
  };
  const auto put_state = [&] {
    tunesim::state_t s{};
    app::StateExtras extras;
    extras.replay_mode = 2;  // replaying
    extras.tuning_revision = revision;
    app::fill_state(loop, extras, s);
    const auto b = encode(s);
    check(log.write_lcm(ch_state, b.data(), b.size(), mcap_log::sim_time_ns(w.tick, dt)).message());
  };
  uint64_t frames_written = 0;
  double render_ms = 0;
  const auto put_frame = [&] {
    FrameOverlay overlay;
    overlay.replaying = true;
    FrameResult f = renderer->render(w, overlay, *fparams);
    if (!f.ok) return check("frames: tick " + std::to_string(w.tick) + ": " + f.error);
    render_ms += f.render_ms;
    ++frames_written;
    check(log.write_png(ch_frame, f.bytes, mcap_log::sim_time_ns(w.tick, dt), "tunesim/" + o.camera).message());
  };

  const auto t0 = std::chrono::steady_clock::now();
  put_tuning(w.tick);
  if (w.tick % state_every == 0) put_state();
  if (fparams && w.tick % frame_every == 0) put_frame();
  Snapshot snap;
  InputValues before = h.values_at(w.tick);
  History::Cursor cursor = h.cursor_at(w.tick + 1);
  TickInputs in;
  TickReport report;
  uint64_t snapshots_compared = 0;
  std::optional<uint64_t> desync_tick;
  while (w.tick < h.last_tick() && error.empty()) {
    h.read(cursor, in);
    report.events.clear();
    step_world(w, track, in, report);
    const uint64_t t = w.tick;
    const uint64_t t_ns = mcap_log::sim_time_ns(t, dt);
    if (const SnapshotCrc* crc = h.snapshot_crc_at(t)) {
      take_snapshot(registry, w, snap);
      ++snapshots_compared;
      if (snap.crc.whole != crc->whole) {
        desync_tick = t;
        break;
      }
    }
    if (in.tuning) {
      ++revision;
      put_tuning(t);
    }
    int8_t mask = 0;
    if (changed(in.values.throttle, before.throttle)) mask |= tunesim::input_t::THROTTLE;
    if (changed(in.values.brake, before.brake)) mask |= tunesim::input_t::BRAKE;
    if (changed(in.values.steer, before.steer)) mask |= tunesim::input_t::STEER;
    if (changed(in.values.handbrake, before.handbrake)) mask |= tunesim::input_t::HANDBRAKE;
    if (mask != 0 || !in.events.empty()) {
      tunesim::input_t m{};
      m.client_id = "replay";  // the recording keeps what each tick consumed, not who sent it
      m.seq = static_cast<int64_t>(t);
      m.value_mask = mask;
      m.throttle = in.values.throttle;
      m.brake = in.values.brake;
      m.steer = in.values.steer;
      m.handbrake = in.values.handbrake;
      for (InputEvent e : in.events) m.events.push_back(static_cast<int8_t>(e));
      m.event_count = static_cast<int32_t>(m.events.size());
      const auto b = encode(m);
      check(log.write_lcm(ch_input, b.data(), b.size(), t_ns).message());
    }
    before = in.values;
    if (!report.events.empty()) {
      tunesim::events_t ev{};
      app::fill_events(w, report, ev);
      const auto b = encode(ev);
      check(log.write_lcm(ch_events, b.data(), b.size(), t_ns).message());
    }
    if (t % state_every == 0) put_state();
    if (fparams && t % frame_every == 0) put_frame();
  }
  if (desync_tick)
    return fail(o.json,
                o.input + ": desync at snapshot tick " + std::to_string(*desync_tick) +
                    ": the re-simulation differs from the recording (nothing written; run tunesim-replay verify)",
                1);
  if (!error.empty()) return fail(o.json, error);
  if (auto r = log.close(); auto* e = r.if_error()) return fail(o.json, e->message);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  json out = {{"ok", true},
              {"file", o.input},
              {"output", o.output},
              {"first_tick", h.first_tick()},
              {"last_tick", h.last_tick()},
              {"tick_dt_s", dt},
              {"state_every_ticks", state_every},
              {"snapshots_compared", snapshots_compared},
              {"messages",
               {{"STATE", log.messages(ch_state)},
                {"INPUT", log.messages(ch_input)},
                {"EVENTS", log.messages(ch_events)},
                {"TUNING", log.messages(ch_tuning)},
                {"FRAME", frames_written}}},
              {"export_s", seconds},
              {"render_ms", render_ms}};
  if (o.json) {
    std::cout << out.dump(2, ' ', false, json::error_handler_t::replace) << "\n";
  } else {
    std::printf("wrote %s: ticks [%llu, %llu], %llu STATE (every %llu ticks), %llu INPUT, %llu EVENTS, %llu TUNING, %llu FRAME (%.2f s)\n",
                o.output.c_str(), (unsigned long long)h.first_tick(), (unsigned long long)h.last_tick(),
                (unsigned long long)log.messages(ch_state), (unsigned long long)state_every,
                (unsigned long long)log.messages(ch_input), (unsigned long long)log.messages(ch_events),
                (unsigned long long)log.messages(ch_tuning), (unsigned long long)frames_written, seconds);
  }
  return 0;
}

}  // namespace tunesim::replay_tool
