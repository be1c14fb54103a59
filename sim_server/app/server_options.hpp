#pragma once
// Daemon settings: command line options and the optional TOML config file (--config FILE,
// same keys as the long options, e.g. `mode = "max"`). Validated once, with errors naming the
// option, the value and the allowed range.
#include <cstdint>
#include <string>
#include <vector>

#include "sim_server/transport/bus_factory.hpp"
#include "sim_server/util/result.hpp"

namespace tunesim::app {

struct ServerOptions {
  transport::TransportOptions transport;  // --transport, --lcm-url, --dds-domain, --allow-remote
  std::string instance = "sim";           // [A-Za-z0-9_-], 1..32 chars
  double dt_s = 0.001;                    // (0, 0.05] s
  std::string mode = "realtime";          // realtime | factor | max
  double factor = 1.0;                    // [0.01, 100], factor mode
  double state_rate_hz = 100;             // [1, 1/dt]; 1/dt = every tick
  std::string track_path;                 // default <source>/data/tracks/gym.toml
  std::string tuning_path;                // default <source>/data/tunings/default.toml
  bool tuning_path_given = false;         // a missing default tuning falls back to built-in defaults
  std::string log_level = "info";
  bool daemon = false;
  std::string pid_file;
  std::string log_file;                   // --daemon: where stderr goes (default /dev/null)
  bool start_paused = false;
  bool record = true;                     // replay recording on at start (when available)
  bool render = true;                     // start the frame renderer (when available)
  bool render_process = true;             // render in a child process (tunesim-renderer), else on threads of the daemon
  std::string inject_desync;              // TICK:COMPONENT.FIELD, off when empty
  bool print_json = false;                // --json: print the effective settings as JSON at start
  int nice = 0;                           // [-20, 19]: process nice value set at start (negative needs privilege)
  std::string journal_path;               // crash-safe replay journal (append-only); empty = none
  int64_t snapshot_interval_ticks = 100;  // [1, 1000000]: replay snapshot every N ticks (1 = every tick)
  int64_t history_budget_mb = 256;        // [8, 65536]: replay history memory, keyframes included
  std::string key_file;                   // authentication key; empty = transport::default_key_path()
  bool insecure = false;                  // accept unauthenticated control messages, sign nothing
  std::string data_dir;                   // SAVE / LOAD names live here; default default_data_dir() (set by parse)
  bool data_dir_given = false;            // an unusable default only disables SAVE / LOAD; a given one is fatal
  int64_t max_load_bytes = 256ll << 20;   // [1 MiB, 16 GiB]: LOAD refuses larger files (checked before reading)
  std::string journal_fsync = "interval"; // never | interval | every
  int64_t journal_fsync_interval_ms = 100;  // [1, 60000], journal_fsync = interval
  int rt_priority = 0;                    // [0, 99]: SCHED_FIFO priority of the sim thread; 0 = normal scheduling
  int sim_slice_us = 100;                 // 0 or [100, 100000]: the sim thread's scheduler slice (app/thread_slice.hpp); 0 = kernel default
};

// Parses argv (and --config). Returns -1 to continue, else the exit status: 0 after --help, 2
// after an option CLI11 cannot parse (CLI11 has then printed which option and why).
int parse_server_options(int argc, char** argv, ServerOptions& out);
// All problems, each an Error naming option, value and range; empty when valid. A list rather
// than one Result<void>: the daemon prints each problem on its own line, so a user fixes every
// option in one go, and each keeps its own field / value / range.
std::vector<Error> validate_server_options(const ServerOptions& o);
// Ticks between STATE messages: max(1, round(1 / (dt * rate))).
int state_every_ticks(const ServerOptions& o);

}  // namespace tunesim::app
