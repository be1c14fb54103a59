// tunesim-server: the simulation daemon (see server.hpp). Exit status: 0 after a clean
// shutdown (SIGINT / SIGTERM) or --help, 1 when start-up fails, 2 on bad options.
#include <signal.h>
#include <sys/resource.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <thread>

#include "sim_server/app/daemonize.hpp"
#include "sim_server/app/log.hpp"
#include "sim_server/app/server.hpp"

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }
}  // namespace

int main(int argc, char** argv) {
  using namespace tunesim::app;
  ServerOptions options;
  const int rc = parse_server_options(argc, argv, options);
  if (rc >= 0) return rc;
  if (auto errors = validate_server_options(options); !errors.empty()) {
    for (auto& e : errors) std::fprintf(stderr, "tunesim-server: %s\n", e.message.c_str());
    return 2;
  }
  if (options.print_json) {
    nlohmann::ordered_json j;
    j["transport"] = options.transport.transport;
    j["lcm_url"] = options.transport.lcm_url;
    j["dds_domain"] = options.transport.dds_domain;
    j["instance"] = options.instance;
    j["dt_s"] = options.dt_s;
    j["mode"] = options.mode;
    j["factor"] = options.factor;
    j["state_rate_hz"] = options.state_rate_hz;
    j["track"] = options.track_path;
    j["tuning"] = options.tuning_path;
    j["daemon"] = options.daemon;
    j["pid_file"] = options.pid_file;
    j["journal"] = options.journal_path;
    j["journal_fsync"] = options.journal_fsync;
    j["journal_fsync_interval_ms"] = options.journal_fsync_interval_ms;
    j["data_dir"] = options.data_dir;
    j["max_load_bytes"] = options.max_load_bytes;
    j["snapshot_interval_ticks"] = options.snapshot_interval_ticks;
    j["history_budget_mb"] = options.history_budget_mb;
    j["rt_priority"] = options.rt_priority;
    j["sim_slice_us"] = options.sim_slice_us;
    j["key_file"] = options.key_file;
    j["insecure"] = options.insecure;
    j["allow_remote"] = options.transport.allow_remote;
    std::printf("%s\n", j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
    std::fflush(stdout);
  }

  int ready_fd = -1;
  if (options.daemon) {
    auto daemon = daemonize(options.log_file);
    if (auto* e = daemon.if_error()) {
      std::fprintf(stderr, "tunesim-server: %s\n", e->message.c_str());
      return 1;
    }
    ready_fd = *daemon;
  }

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGPIPE, SIG_IGN);

  // Before any thread exists, so every thread (bus, DDS / LCM internals, sim) inherits it.
  if (options.nice != 0 && setpriority(PRIO_PROCESS, 0, options.nice) != 0)
    log_warn("nice = " + std::to_string(options.nice) + " not applied (needs CAP_SYS_NICE); running at the default priority");

  Server server(options);
  tunesim::Result<void> started = server.init();
  if (started) started = server.start();
  if (started && !options.pid_file.empty()) started = write_pid_file(options.pid_file);
  const std::string err = started.message();
  if (!err.empty()) {
    log_error(err);
    report_ready(ready_fd, err);
    if (!options.daemon) std::fprintf(stderr, "tunesim-server: start-up failed\n");
    return 1;
  }
  report_ready(ready_fd, "");
  server.run_status_loop(g_stop);
  server.shutdown();
  remove_pid_file(options.pid_file);
  if (server.renderer_started()) {
    // Everything that must outlive the process is done: journal flushed, replies sent, threads
    // of the daemon joined. What is left are Mesa's exit handlers, which wait for llvmpipe's
    // threads; those run at SCHED_IDLE, and on a busy machine that wait took 1.4 s to over a
    // minute. So the process ends here, without them.
    std::fflush(nullptr);
    std::_Exit(0);
  }
  return 0;
}
