// tunesim-replay: re-simulates a replay file without a server and checks every snapshot CRC.
//   tunesim-replay verify FILE [--json] [--from TICK] [--to TICK] [--inject-desync TICK:COMPONENT.FIELD]
//   tunesim-replay info FILE [--json]
//   tunesim-replay export FILE -o OUT.mcap [--state-rate HZ] [--frames ...]   (mcap_export.hpp)
// Exit status: 0 every CRC matched (info: file is valid), 1 desync, 2 bad file or usage.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <variant>

#include "sim_server/config/track_file.hpp"
#include "sim_server/replay/replay_engine.hpp"
#include "sim_server/replay/replay_file.hpp"
#include "sim_server/replay/world_processors.hpp"
#ifdef TUNESIM_REPLAY_HAS_EXPORT
#include "sim_server/replay/tool/mcap_export.hpp"
#endif

using namespace tunesim;
using json = nlohmann::json;

namespace {

// Strings from a file may be any bytes: invalid UTF-8 is printed as U+FFFD, never thrown.
std::string dump(const json& j) { return j.dump(2, ' ', false, json::error_handler_t::replace); }

json desync_json(const DesyncReport& d) {
  json fields = json::array();
  for (const auto& f : d.fields)
    fields.push_back({{"component", f.component}, {"field", f.field}, {"recorded", f.recorded}, {"replayed", f.replayed}});
  return {{"first_diverging_tick", d.first_diverging_tick}, {"detected_at_tick", d.detected_at_tick},
          {"last_matching_tick", d.last_matching_tick}, {"components", d.components},
          {"fields_tick", d.fields_tick}, {"fields_exact", d.fields_exact}, {"fields", fields},
          {"summary", d.summary()}};
}

json origin_json(const BuildOrigin& o) { return {{"arch", o.arch}, {"math", o.math}}; }
// This build, which re-simulates: its architecture and math source, and the CPU it runs on.
json verifier_json() {
  json j = origin_json(build_origin(build_fingerprint()));
  j["cpu_has_fma"] = cpu_has_fma();
  j["build_fingerprint"] = build_fingerprint();
  return j;
}

json header_json(const LoadedRecording& lr, const std::string& path) {
  const auto& r = lr.recording;
  const auto& h = r.history;
  json comps = json::array();
  for (const auto& c : r.header.components) comps.push_back({{"name", c.name}, {"bytes", c.byte_size}});
  return {{"file", path},
          {"file_bytes", lr.file_bytes},
          {"format_version", r.header.format_version},
          {"journal", r.header.journal},
          {"tick_dt_s", r.header.tick_dt_s},
          {"snapshot_interval_ticks", r.header.snapshot_interval_ticks},
          {"track", r.header.track_name},
          {"build_fingerprint", r.header.build_fingerprint},
          {"same_build", r.header.build_fingerprint == build_fingerprint()},
          {"recorded_by", origin_json(build_origin(r.header.build_fingerprint))},
          {"verified_by", verifier_json()},
          {"first_tick", h.first_tick()},
          {"last_tick", h.last_tick()},
          {"ticks", h.last_tick() - h.first_tick()},
          {"snapshot_crcs", h.snapshot_crcs().size()},
          {"keyframes", r.keyframes.count()},
          {"components", comps},
          {"warnings", lr.warnings}};
}

int fail(bool as_json, const std::string& message) {
  if (as_json) std::cout << dump(json{{"ok", false}, {"error", message}}) << "\n";
  else std::cerr << "error: " << message << "\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"tunesim-replay: verify and inspect tunesim replay files offline (no server needed)"};
  app.require_subcommand(1);
  std::string path, inject;
  bool as_json = false;
  std::optional<uint64_t> from, to;

  auto* verify = app.add_subcommand("verify", "re-simulate FILE and compare every snapshot CRC; exit 0 only if all match");
  verify->add_option("file", path, "replay file or journal")->required();
  verify->add_flag("--json", as_json, "print the result as JSON");
  verify->add_option("--from", from, "start at the keyframe at or before this tick");
  verify->add_option("--to", to, "stop after this tick");
  verify->add_option("--inject-desync", inject, "perturb COMPONENT.FIELD right after TICK (tests the detector)");

  auto* info = app.add_subcommand("info", "print FILE's header and history range; exit 0 if it loads");
  info->add_option("file", path, "replay file or journal")->required();
  info->add_flag("--json", as_json, "print as JSON");

#ifdef TUNESIM_REPLAY_HAS_EXPORT
  replay_tool::ExportOptions export_options;
  auto* exporter = replay_tool::add_export_command(app, export_options);
#endif

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
#ifdef TUNESIM_REPLAY_HAS_EXPORT
  if (exporter->parsed()) return replay_tool::run_export(export_options);
#endif

  SnapshotRegistry registry;
  register_world_processors(registry);
  auto loaded = read_recording(path, registry);
  if (auto* e = loaded.if_error()) return fail(as_json, e->message);
  const auto& lr = *loaded;
  json out = header_json(lr, path);
  if (!as_json)
    for (const auto& w : lr.warnings) std::cerr << "warning: " << w << "\n";

  if (info->parsed()) {
    if (as_json) {
      out["ok"] = true;
      std::cout << dump(out) << "\n";
    } else {
      std::printf("%s: format %u%s, track %s, dt %.6g s, ticks [%llu, %llu], %zu snapshot CRCs every %u ticks, %zu keyframes\n",
                  path.c_str(), lr.recording.header.format_version, lr.recording.header.journal ? " (journal)" : "",
                  lr.recording.header.track_name.c_str(), lr.recording.header.tick_dt_s,
                  (unsigned long long)lr.recording.history.first_tick(), (unsigned long long)lr.recording.history.last_tick(),
                  lr.recording.history.snapshot_crcs().size(), lr.recording.header.snapshot_interval_ticks,
                  lr.recording.keyframes.count());
      std::printf("build: %s\n", lr.recording.header.build_fingerprint.c_str());
      for (size_t i = 0; i < registry.size(); ++i) std::printf("  %s\n", registry.at(i).describe().c_str());
    }
    return 0;
  }

  VerifyOptions opt;
  opt.from_tick = from;
  opt.to_tick = to;
  if (!inject.empty()) {
    auto f = parse_fault_injection(inject, registry);
    if (auto* e = f.if_error()) return fail(as_json, e->message);
    opt.fault = *f;
  }
  auto track_or = parse_track_toml(lr.recording.header.track_toml, path + " (track '" + lr.recording.header.track_name + "')");
  if (auto* e = track_or.if_error()) return fail(as_json, e->message);
  const Track& track = *track_or;

  const auto t0 = std::chrono::steady_clock::now();
  const auto verified = verify_recording(registry, track, lr.recording, opt);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (auto* e = verified.if_error()) return fail(as_json, e->message);
  const VerifyResult& r = *verified;

  const double sim_s = double(r.ticks_simulated) * lr.recording.header.tick_dt_s;
  out["ok"] = r.matched();
  out["from_tick"] = r.from_tick;
  out["to_tick"] = r.to_tick;
  out["ticks_simulated"] = r.ticks_simulated;
  out["snapshots_compared"] = r.snapshots_compared;
  out["verify_s"] = seconds;
  out["real_time_factor"] = seconds > 0 ? sim_s / seconds : 0.0;
  if (opt.fault) out["inject_desync"] = inject;
  if (r.desync) out["desync"] = desync_json(*r.desync);
  if (as_json) {
    std::cout << dump(out) << "\n";
  } else if (r.matched()) {
    std::printf("OK: %llu ticks [%llu, %llu] re-simulated, %llu snapshots compared, all CRCs match (%.3f s, %.0fx real time)\n",
                (unsigned long long)r.ticks_simulated, (unsigned long long)r.from_tick, (unsigned long long)r.to_tick,
                (unsigned long long)r.snapshots_compared, seconds, seconds > 0 ? sim_s / seconds : 0.0);
  } else {
    std::printf("%s\n", r.desync->summary().c_str());
  }
  return r.matched() ? 0 : 1;
}
