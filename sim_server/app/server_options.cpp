#include "sim_server/app/server_options.hpp"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <sstream>

#include <tunesim/request_t.hpp>

#include "msgs/run_modes.hpp"
#include "sim_server/app/data_dir.hpp"
#include "sim_server/app/log.hpp"
#include "sim_server/config/data_path.hpp"
#include "sim_server/tuning/parameter_table.hpp"


namespace tunesim::app {

namespace {
std::string num(double v) { return format_number(v); }  // exact: integers never as 2.14748e+09
}  // namespace

int parse_server_options(int argc, char** argv, ServerOptions& o) {
  CLI::App app{"tunesim-server: the tunesim simulation daemon. Runs the car at a fixed tick rate and\n"
               "serves STATE / STATUS / EVENTS / TUNING and INPUT / REQUEST / FRAME_REQUEST over\n"
               "LCM or Cyclone DDS (channels TUNESIM/<instance>/..., see msgs/README.md).",
               "tunesim-server"};
  app.set_config("--config", "", "TOML config file with the same keys as the long options");
  app.add_option("--transport", o.transport.transport,
                 "lcm | dds. DDS: one typed topic per channel (TUNESIM/<instance>/STATE is a tunesim::state_t "
                 "with the fields of msgs/state_t.lcm); DDS tools on this host see them with the shipped "
                 "CYCLONEDDS_URI=file://$PWD/data/dds/cyclonedds-loopback.xml cyclonedds subscribe TUNESIM/sim/STATE")
      ->capture_default_str();
  app.add_option("--lcm-url", o.transport.lcm_url,
                 "LCM URL. Default udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304: this host only (ttl=0 "
                 "keeps what it sends on this host, and datagrams whose source is not an address of this host are "
                 "dropped). A URL with ttl=1 reaches the local network and needs --allow-remote");
  app.add_flag("--allow-remote", o.transport.allow_remote,
               "LCM: also accept datagrams from other hosts (network use; anyone on the network can then reach "
               "the daemon, so keep authentication on and copy the key file to the client hosts)");
  app.add_option("--key-file", o.key_file,
                 "authentication key (64 hex digits, mode 0600); created on first start. Default "
                 "$XDG_CONFIG_HOME/tunesim/key or ~/.config/tunesim/key; copy it to other hosts' clients");
  app.add_flag("--insecure", o.insecure,
               "turn authentication off: accept INPUT / REQUEST / FRAME_REQUEST without a valid tag and sign "
               "nothing (STATUS says auth_mode \"insecure\")");
  app.add_option("--dds-domain", o.transport.dds_domain, "DDS domain id [0, 230]")->capture_default_str();
  app.add_option("--dds-interface", o.transport.dds_interface,
                 "DDS: join the domain on this IPv4 interface address, with multicast discovery on that network "
                 "(clients on other hosts pass the same option with their address and a copy of the key file). "
                 "Default: this host only (loopback, no multicast; the same configuration as "
                 "data/dds/cyclonedds-loopback.xml, which third-party DDS tools can use as CYCLONEDDS_URI). "
                 "CYCLONEDDS_URI, when set, overrides both");
  app.add_option("--instance", o.instance, "instance name in channel names TUNESIM/<instance>/...")
      ->capture_default_str();
  app.add_option("--dt", o.dt_s, "tick length in seconds, (0, 0.05]")->capture_default_str();
  app.add_option("--mode", o.mode, "run mode: realtime | factor | max")->capture_default_str();
  app.add_option("--factor", o.factor, "speed factor for --mode factor, [0.01, 100]")->capture_default_str();
  app.add_option("--state-rate-hz", o.state_rate_hz, "STATE rate in Hz, [1, 1/dt] (1/dt = every tick)")
      ->capture_default_str();
  app.add_option("--track", o.track_path, "track TOML file (default data/tracks/gym.toml)");
  auto* tuning = app.add_option("--tuning", o.tuning_path, "designer tuning TOML (default data/tunings/default.toml)");
  app.add_option("--log-level", o.log_level, "debug | info | warn | error | off")->capture_default_str();
  app.add_flag("--daemon", o.daemon, "detach into the background once started (see --pid-file)");
  app.add_option("--pid-file", o.pid_file, "write the daemon's pid to this file (removed at exit)");
  app.add_option("--log-file", o.log_file, "with --daemon: append the log to this file");
  app.add_flag("--paused", o.start_paused, "start paused (tick 0 until PLAY or STEP)");
  app.add_option("--record", o.record, "record replay history from the start: true | false")->capture_default_str();
  app.add_option("--render", o.render, "start the offscreen frame renderer: true | false")->capture_default_str();
  app.add_option("--render-process", o.render_process,
                 "render frames in a process of their own (tunesim-renderer beside this program, SCHED_IDLE, in "
                 "this daemon's session), so rendering never shares the sim thread's address space; false: on "
                 "SCHED_IDLE threads of the daemon, which made more ticks late in the measurements (README, frame "
                 "lateness): true | false")
      ->capture_default_str();
  app.add_option("--inject-desync", o.inject_desync,
                 "fault injection for tests: perturb COMPONENT.FIELD after tick TICK of a replay (TICK:COMPONENT.FIELD)");
  app.add_option("--nice", o.nice,
                 "scheduling nice value for the daemon's threads, [-20, 19]; negative values (higher priority, "
                 "needs CAP_SYS_NICE) keep ticks on time on a busy machine")
      ->capture_default_str();
  app.add_option("--journal", o.journal_path,
                 "while recording, append history to this crash-safe journal; an input is acknowledged only once "
                 "its tick is written to the file (kill -9 loses no acknowledged input; while paused: after the next "
                 "STEP or PLAY). An existing FILE is never "
                 "truncated: it is moved aside to FILE.1 (or the first free FILE.N) at start. After a crash "
                 "`tunesim-replay verify FILE` reads it");
  app.add_option("--journal-fsync", o.journal_fsync,
                 "how often the journal is also flushed to disk (fdatasync): never (the kernel decides, ~30 s), "
                 "interval (every --journal-fsync-interval-ms, on a background thread: a power loss loses at most "
                 "about that much acknowledged input) or every (each write, on the sim thread: nothing is lost, "
                 "ticks may be late by a disk flush)")
      ->capture_default_str();
  app.add_option("--journal-fsync-interval-ms", o.journal_fsync_interval_ms,
                 "journal fdatasync interval for --journal-fsync interval, [1, 60000] ms")
      ->capture_default_str();
  app.add_option("--data-dir", o.data_dir,
                 "directory of the files SAVE writes and LOAD reads, by plain name only (no '/', '..', symlinks); "
                 "created with mode 0700 (default $XDG_DATA_HOME/tunesim or ~/.local/share/tunesim)");
  app.add_option("--max-load-bytes", o.max_load_bytes,
                 "LOAD refuses replay files larger than this, [1048576, 17179869184] bytes")
      ->capture_default_str();
  app.add_option("--snapshot-interval", o.snapshot_interval_ticks,
                 "replay snapshot (CRC keyframe) every N ticks, [1, 1000000]; 1 = every tick")
      ->capture_default_str();
  app.add_option("--history-budget-mb", o.history_budget_mb,
                 "memory for the replay history, [8, 65536] MiB: per-tick input records and state hashes, snapshot "
                 "CRC records and keyframes together (keyframes at most a quarter of it, older ones thinned). Past "
                 "it the oldest ticks are dropped from memory (kept in the --journal file, if any); STATUS shows the "
                 "kept range (replay.first_tick) and memory (replay.memory_bytes, replay.budget_bytes)")
      ->capture_default_str();
  app.add_option("--rt-priority", o.rt_priority,
                 "real-time (SCHED_FIFO) priority of the sim thread, [0, 99]; 0 = normal scheduling. Needs "
                 "CAP_SYS_NICE; keeps tick lateness low when other processes load the machine")
      ->capture_default_str();
  app.add_option("--sim-slice-us", o.sim_slice_us,
                 "scheduler slice of the sim thread under normal scheduling, 0 or [100, 100000] us; 0 = the kernel's "
                 "default. The short default lets the waking sim thread preempt other processes' busy threads at "
                 "once (EEVDF, Linux 6.12+; same CPU share, no privilege needed): fewer late ticks with and without "
                 "frames streaming (see the README)")
      ->capture_default_str();
  app.add_flag("--json", o.print_json, "print the effective settings as one JSON line at start");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  o.tuning_path_given = tuning->count() > 0 || !o.tuning_path.empty();
  if (!o.insecure && o.key_file.empty()) o.key_file = transport::default_key_path();
  if (!o.key_file.empty() && o.key_file[0] != '/') {  // --daemon changes directory
    char cwd[4096];
    if (::getcwd(cwd, sizeof cwd)) o.key_file = std::string(cwd) + "/" + o.key_file;
  }
  if (o.track_path.empty()) o.track_path = default_data_path("tracks/gym.toml");
  if (o.tuning_path.empty()) o.tuning_path = default_data_path("tunings/default.toml");
  o.data_dir_given = !o.data_dir.empty();
  if (o.data_dir.empty()) o.data_dir = default_data_dir();
  return -1;
}

namespace {
// One problem: message as the user reads it, with the option, the value and what is allowed.
Error bad(std::string message, std::string field, std::string value, std::string range) {
  return Error{std::move(message), std::move(field), std::move(value), std::move(range)};
}
}  // namespace

std::vector<Error> validate_server_options(const ServerOptions& o) {
  std::vector<Error> errors;
  if (auto v = transport::validate_transport_options(o.transport); !v) errors.push_back(v.error());
  bool name_ok = !o.instance.empty() && o.instance.size() <= 32;
  for (char c : o.instance)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) name_ok = false;
  if (!name_ok)
    errors.push_back(bad("instance = '" + o.instance + "' must be 1..32 characters of [A-Za-z0-9_-]", "instance",
                         o.instance, "[A-Za-z0-9_-]{1,32}"));
  const bool dt_ok = std::isfinite(o.dt_s) && o.dt_s > 0 && o.dt_s <= 0.05;
  if (!dt_ok) errors.push_back(bad("dt = " + num(o.dt_s) + " s out of range (0, 0.05]", "dt", num(o.dt_s), "(0, 0.05]"));
  if (!msgs::run_mode_from_name(o.mode))
    errors.push_back(bad("mode = '" + o.mode + "' is not one of: realtime, factor, max", "mode", o.mode,
                         "realtime, factor, max"));
  using R = tunesim::request_t;
  if (!(std::isfinite(o.factor) && o.factor >= R::MIN_SPEED_FACTOR && o.factor <= R::MAX_SPEED_FACTOR)) {
    const std::string range = "[" + num(R::MIN_SPEED_FACTOR) + ", " + num(R::MAX_SPEED_FACTOR) + "]";
    errors.push_back(bad("factor = " + num(o.factor) + " out of range " + range, "factor", num(o.factor), range));
  }
  if (dt_ok) {
    const double max_rate = 1.0 / o.dt_s;
    if (!(std::isfinite(o.state_rate_hz) && o.state_rate_hz >= 1 && o.state_rate_hz <= max_rate * (1 + 1e-9))) {
      const std::string range = "[1, " + num(max_rate) + "]";
      errors.push_back(bad("state-rate-hz = " + num(o.state_rate_hz) + " out of range " + range + " (1/dt = every tick)",
                           "state-rate-hz", num(o.state_rate_hz), range));
    }
  }
  // An integer option outside [lo, hi] (the range text as the user reads it).
  auto int_range = [&](const char* field, int64_t v, bool ok, const std::string& range) {
    if (!ok)
      errors.push_back(bad(std::string(field) + " = " + std::to_string(v) + " out of range " + range, field,
                           std::to_string(v), range));
  };
  int_range("nice", o.nice, o.nice >= -20 && o.nice <= 19, "[-20, 19]");
  int_range("snapshot-interval", o.snapshot_interval_ticks,
            o.snapshot_interval_ticks >= 1 && o.snapshot_interval_ticks <= 1000000, "[1, 1000000]");
  int_range("history-budget-mb", o.history_budget_mb, o.history_budget_mb >= 8 && o.history_budget_mb <= 65536,
            "[8, 65536]");
  int_range("max-load-bytes", o.max_load_bytes, o.max_load_bytes >= (1ll << 20) && o.max_load_bytes <= (16ll << 30),
            "[1048576, 17179869184]");
  if (o.journal_fsync != "never" && o.journal_fsync != "interval" && o.journal_fsync != "every")
    errors.push_back(bad("journal-fsync = '" + o.journal_fsync + "' is not one of: never, interval, every",
                         "journal-fsync", o.journal_fsync, "never, interval, every"));
  int_range("journal-fsync-interval-ms", o.journal_fsync_interval_ms,
            o.journal_fsync_interval_ms >= 1 && o.journal_fsync_interval_ms <= 60000, "[1, 60000]");
  int_range("rt-priority", o.rt_priority, o.rt_priority >= 0 && o.rt_priority <= 99, "[0, 99]");
  if (o.sim_slice_us != 0 && (o.sim_slice_us < 100 || o.sim_slice_us > 100000))
    errors.push_back(bad("sim-slice-us = " + std::to_string(o.sim_slice_us) + " out of range: 0 or [100, 100000]",
                         "sim-slice-us", std::to_string(o.sim_slice_us), "0 or [100, 100000]"));
  LogLevel level;
  if (!parse_log_level(o.log_level, level))
    errors.push_back(bad("log-level = '" + o.log_level + "' is not one of: debug, info, warn, error, off", "log-level",
                         o.log_level, "debug, info, warn, error, off"));
  return errors;
}

int state_every_ticks(const ServerOptions& o) {
  const double ticks = 1.0 / (o.dt_s * o.state_rate_hz);
  const long n = std::lround(ticks);
  return n < 1 ? 1 : static_cast<int>(n);
}

}  // namespace tunesim::app
