// `tunesim record -o OUT.mcap`: records the live bus of one server instance into an MCAP file
// for Foxglove and PlotJuggler (clients/mcap): every chosen channel as JSON with the JSON
// Schema of its .lcm type, FRAME as foxglove.CompressedImage (PNG frames that some client asked
// for). Log and publish times are simulation time: a message's own tick (STATE, EVENTS,
// FRAME, STATUS), else the tick of the latest STATE (TUNING, which the daemon repeats with its
// first applied_tick, INPUT, ...), times the STATE's tick_dt_s. Messages without a valid
// authentication tag are not recorded.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "clients/cli/client.hpp"
#include "clients/cli/commands.hpp"
#include "clients/cli/output.hpp"
#include "clients/cli/signals.hpp"
#include "clients/mcap/lcm_json_schema.hpp"
#include "clients/mcap/mcap_log.hpp"
#include "msgs/channels.hpp"
#include "sim_server/transport/lcm_codec.hpp"
#include "tunesim/frame_t.hpp"

namespace tunesim::cli {
namespace {

// Channels `record` knows, with their LCM type ("" = FRAME, written as an image).
const std::map<std::string, std::string>& recordable() {
  static const std::map<std::string, std::string> k = {
      {"STATE", "tunesim.state_t"},   {"INPUT", "tunesim.input_t"},         {"EVENTS", "tunesim.events_t"},
      {"TUNING", "tunesim.tuning_t"}, {"STATUS", "tunesim.status_t"},       {"INPUT_ACK", "tunesim.input_ack_t"},
      {"REQUEST", "tunesim.request_t"}, {"REPLY", "tunesim.reply_t"},       {"FRAME", ""}};
  return k;
}

std::string upper(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  return s;
}

std::string known_list() {
  std::string s;
  for (const auto& [name, type] : recordable()) s += (s.empty() ? "" : ", ") + name;
  return s;
}

struct RecordArgs {
  std::string output;
  bool overwrite = false;
  std::optional<double> duration_s;  // none: until Ctrl-C / SIGTERM
  std::string channels = "STATE,INPUT,EVENTS,TUNING";
};

// Shared by the bus thread (writes) and the main thread (close, counts).
struct Recorder {
  std::mutex mutex;
  mcap_log::McapLog log;
  std::map<std::string, int> channel_ids;      // by short channel name
  std::map<std::string, uint64_t> refused;     // no / bad tag, or malformed, by short name
  std::unique_ptr<transport::MessageAuth> verifier;  // null with --insecure
  int64_t last_state_tick = 0;
  double tick_dt_s = 0.001;  // the daemon's default until a STATE says otherwise
  int64_t previous_state_tick = -1;
  uint64_t state_ticks_backwards = 0;
  std::string write_error;

  void on_message(const std::string& name, const transport::ReceivedMessage& m) {
    std::lock_guard<std::mutex> lock(mutex);
    if (verifier && verifier->verify(m.data, m.size) != transport::AuthCheck::Ok) {
      ++refused[name];
      return;
    }
    const int ch = channel_ids.at(name);
    if (name == "FRAME") {
      tunesim::frame_t f;
      if (!transport::decode_message(m, f)) {
        ++refused[name];
        return;
      }
      if (!f.ok || f.format != 0) return;  // only PNG frames are images
      keep(log.write_png(ch, f.data, mcap_log::sim_time_ns(static_cast<uint64_t>(std::max<int64_t>(f.tick, 0)), tick_dt_s),
                         "tunesim/frame").message());
      return;
    }
    nlohmann::ordered_json j;
    if (!mcap_log::lcm_message_json(msgs::tunesim_schema(), m.data, m.size, j)) {
      ++refused[name];
      return;
    }
    int64_t tick = last_state_tick;
    if (name == "STATE") {
      tick = j.value("tick", int64_t{0});
      const double dt = j.value("tick_dt_s", 0.0);
      if (std::isfinite(dt) && dt > 0) tick_dt_s = dt;
      if (tick < previous_state_tick) ++state_ticks_backwards;  // a reset of the daemon, or a revert
      previous_state_tick = tick;
      last_state_tick = tick;
    } else if (j.contains("tick") && j["tick"].is_number_integer()) {
      tick = j["tick"].get<int64_t>();
    }
    keep(log.write_json(ch, j, mcap_log::sim_time_ns(static_cast<uint64_t>(std::max<int64_t>(tick, 0)), tick_dt_s)).message());
  }
  void keep(std::string e) {
    if (write_error.empty() && !e.empty()) write_error = std::move(e);
  }
};

}  // namespace

void add_record_command(CLI::App& app, CommonOptions& o, Commands& out) {
  auto a = std::make_shared<RecordArgs>();
  Command c;
  c.app = app.add_subcommand("record",
                             "Record the live bus into an MCAP file (JSON + JSON Schema channels, sim-time stamps) "
                             "for Foxglove / PlotJuggler");
  c.app->add_option("-o,--output", a->output, "the MCAP file to write")->required();
  c.app->add_flag("--overwrite", a->overwrite, "replace OUT if it exists");
  c.app->add_option("--duration", a->duration_s, "stop after this many wall-clock seconds, (0, 86400] (default: at Ctrl-C)");
  c.app->add_option("--channels", a->channels, "comma-separated channels: " + known_list())->capture_default_str();
  c.run = [&o, a] {
    const std::string cmd = "record";
    std::string err = finish_common_options(o).message();
    if (!err.empty()) return report_error(cmd, err, kExitUsage, o.json);
    if (a->duration_s && !(std::isfinite(*a->duration_s) && *a->duration_s > 0 && *a->duration_s <= 86400)) {
      char b[64];
      std::snprintf(b, sizeof b, "%g", *a->duration_s);
      return report_error(cmd, std::string("duration = ") + b + " is not allowed: must be in (0, 86400] s", kExitUsage, o.json);
    }
    std::vector<std::string> names;
    std::stringstream ss(a->channels);
    for (std::string part; std::getline(ss, part, ',');) {
      const std::string n = upper(part);
      if (!recordable().count(n))
        return report_error(cmd, "channels: '" + part + "' is not one of " + known_list(), kExitUsage, o.json);
      if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
    }
    if (names.empty()) return report_error(cmd, "channels = '' names no channel; one or more of " + known_list(), kExitUsage, o.json);

    auto rec = std::make_shared<Recorder>();
    if (auto e = rec->log.open("output", a->output, a->overwrite).message(); !e.empty()) return report_error(cmd, e, kExitUsage, o.json);
    if (!o.insecure) {
      auto key = client_key(o);
      if (auto* e = key.if_error()) return report_error(cmd, e->message, kExitTransport, o.json);
      rec->verifier = std::make_unique<transport::MessageAuth>(**key);
    }
    auto made = make_bus(o);
    if (auto* e = made.if_error()) return report_error(cmd, e->message, kExitTransport, o.json);
    std::unique_ptr<transport::Bus> bus = std::move(*made);
    for (const std::string& n : names) {
      const std::string topic = channels::name(o.instance, n);
      const std::string& type = recordable().at(n);
      rec->channel_ids[n] = type.empty() ? rec->log.image_channel(topic) : rec->log.lcm_channel(topic, type);
      auto id = bus->subscribe(topic, [rec, n](const transport::ReceivedMessage& m) { rec->on_message(n, m); });
      bus->set_queue_capacity(id, 4096);
    }
    rec->log.metadata("tunesim", {{"instance", o.instance}, {"transport", bus->kind()}, {"endpoint", bus->endpoint()},
                                  {"channels", a->channels}});
    if (auto e = bus->start(); !e) return report_error(cmd, e.message(), kExitTransport, o.json);
    install_stop_signals();
    const auto t0 = std::chrono::steady_clock::now();
    while (!stop_requested()) {
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (a->duration_s && elapsed >= *a->duration_s) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    bus->stop();  // no handler runs after this
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::lock_guard<std::mutex> lock(rec->mutex);
    if (!rec->write_error.empty()) return report_error(cmd, rec->write_error, kExitFailed, o.json);
    nlohmann::json counts = nlohmann::json::object(), refused = nlohmann::json::object();
    for (const std::string& n : names) {
      counts[n] = rec->log.messages(rec->channel_ids[n]);
      if (rec->refused[n]) refused[n] = rec->refused[n];
    }
    const uint64_t total = rec->log.total_messages();
    if (auto e = rec->log.close().message(); !e.empty()) return report_error(cmd, e, kExitFailed, o.json);
    const bool want_state = std::find(names.begin(), names.end(), "STATE") != names.end();
    if (want_state && counts["STATE"] == 0) {
      std::string why = "no STATE on " + channels::name(o.instance, "STATE") + " in " + std::to_string(seconds) +
                        " s (is tunesim-server running and not paused?)";
      if (refused.contains("STATE")) why += "; every STATE was refused: is the server using another key file? (--key-file)";
      return report_error(cmd, a->output + " written, but " + why, kExitTimeout, o.json);
    }
    if (o.json) {
      std::cout << nlohmann::json{{"ok", true}, {"command", cmd}, {"output", a->output}, {"seconds", seconds},
                                  {"messages", counts}, {"refused", refused}, {"total", total},
                                  {"state_ticks_backwards", rec->state_ticks_backwards}}
                       .dump(2)
                << "\n";
    } else {
      std::printf("recorded %llu messages to %s in %.1f s:", static_cast<unsigned long long>(total), a->output.c_str(), seconds);
      for (auto& [n, v] : counts.items()) std::printf(" %s %llu", n.c_str(), static_cast<unsigned long long>(v.get<uint64_t>()));
      std::printf("\n");
      for (auto& [n, v] : refused.items())
        std::fprintf(stderr, "tunesim record: %llu %s messages refused (no valid authentication tag or malformed)\n",
                     static_cast<unsigned long long>(v.get<uint64_t>()), n.c_str());
    }
    return static_cast<int>(kExitOk);
  };
  out.push_back(c);
}

}  // namespace tunesim::cli
