#pragma once
// `tunesim-replay export FILE -o OUT.mcap`: re-simulates a replay file (as verify does) and
// writes what the daemon would have published while it ran, as an MCAP file for Foxglove and
// PlotJuggler (clients/mcap): STATE every round(1 / (dt * state_rate)) ticks (ticks that are
// multiples of it, as the daemon's --state-rate-hz), INPUT on every tick whose recorded input
// changed or carried events, EVENTS on every tick with events, TUNING at the start and on every
// recorded retune, and with --frames a rendered PNG every round(1 / (dt * frame_rate)) ticks.
// Times are simulation time (tick * dt, ns). Only files that the replay reader has validated
// (CRCs, ranges, finite values) reach the exporter; snapshot CRCs are checked on the way, so a
// desync stops the export instead of writing values the recording never had.
#include <cstdint>
#include <string>

namespace CLI {
class App;
}

namespace tunesim::replay_tool {

struct ExportOptions {
  std::string input;
  std::string output;
  bool overwrite = false;
  double state_rate_hz = 100;  // (0, 1000]
  std::string instance = "sim";  // topics TUNESIM/<instance>/STATE ... (as on the bus)
  bool frames = false;
  std::string camera = "chase";  // chase | orbit | top
  std::string size = "640x360";  // WIDTHxHEIGHT, [16, 1920] x [16, 1080]
  double frame_rate_hz = 10;     // (0, 1000]
  bool json = false;
};

CLI::App* add_export_command(CLI::App& app, ExportOptions& o);
// Exit status: 0 written, 1 desync (nothing written), 2 bad file, option or output.
int run_export(const ExportOptions& o);

}  // namespace tunesim::replay_tool
