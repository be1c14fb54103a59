// `tunesim watch`: live, human-readable state of the car, refreshed in place.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <iostream>
#include <memory>
#include <thread>

#include "clients/cli/commands.hpp"
#include "clients/cli/duration_text.hpp"
#include "clients/cli/output.hpp"
#include "clients/cli/signals.hpp"
#include "clients/cli/state_view.hpp"

namespace tunesim::cli {

void add_watch_command(CLI::App& app, CommonOptions& o, Commands& out) {
  struct Args {
    double interval_s = 0.1;
    int64_t count = 0;
    bool once = false;
  };
  auto a = std::make_shared<Args>();
  Command c;
  c.app = app.add_subcommand("watch", "Show the live STATE (tick, speed, gear, wheels, inputs), refreshed in place");
  c.app->add_option("--interval", a->interval_s, "Refresh interval, seconds [0.02, 60]")->capture_default_str();
  c.app->add_option("--count", a->count, "Stop after this many refreshes (0 = until Ctrl-C)");
  c.app->add_flag("--once", a->once, "Print the next STATE once and exit");
  c.run = [&o, a] {
    const std::string cmd = "watch";
    std::string err = finish_common_options(o).message();
    if (!err.empty()) return report_error(cmd, err, kExitUsage, o.json);
    if (a->interval_s < 0.02 || a->interval_s > 60)
      return report_error(cmd, "interval = " + decimal_text(a->interval_s) + " out of range [0.02, 60] s",
                          kExitUsage, o.json);
    int code = 0;
    auto client = connect_or_report(cmd, o, &code);
    if (!client) return code;
    install_stop_signals();
    auto first = client->wait_state(-1, o.timeout_s);
    if (!first) {
      // A paused server repeats its STATE once a second: ask whether it is there at all.
      std::string why = "is tunesim-server running?";
      RequestSpec status;
      status.kind = RequestKind::GetStatus;
      if (auto r = client->request(status, 1.0); r && r->ok) {
        const nlohmann::json& p = r->payload;
        bool paused = p.is_object() && p.contains("paused") &&
                      (p["paused"].is_boolean() ? p["paused"].get<bool>() : p["paused"] != 0);
        why = paused ? "the server is paused at tick " + std::to_string(r->tick) +
                           " and answers status, but its STATE did not arrive (lost in transit, or an older server)"
                     : "the server answers status but publishes no STATE";
      }
      if (const std::string auth = client->auth_error(); !auth.empty()) why = auth;
      return report_error(cmd,
                          "timeout: no STATE on " + client->channel(channels::kState) + " within " +
                              decimal_text(o.timeout_s) + " s; " + why,
                          kExitTimeout, o.json);
    }
    if (a->once) {
      const auto m = client->latest_state_message();  // *first, or a newer one
      if (o.json) std::cout << message_to_json(m->encoded).dump(2) << "\n";
      else std::cout << state_panel(m->state);
      return static_cast<int>(kExitOk);
    }
    const bool tty = !o.json && ::isatty(STDOUT_FILENO);
    if (tty) std::cout << "\033[?25l";
    int64_t refreshes = 0;
    auto last_state_time = std::chrono::steady_clock::now();
    int64_t last_tick = -1;
    while (!stop_requested() && (a->count == 0 || refreshes < a->count)) {
      const auto m = client->latest_state_message();
      const tunesim::state_t* s = m ? &m->state : nullptr;
      if (s && s->tick != last_tick) {
        last_tick = s->tick;
        last_state_time = std::chrono::steady_clock::now();
      }
      double silent_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - last_state_time).count();
      if (o.json) {
        std::cout << message_to_json(m->encoded).dump() << "\n" << std::flush;
      } else {
        std::string text = "tunesim watch: " + client->channel(channels::kState) + " on " + client->bus().kind() +
                           "   (Ctrl-C to quit)\n" + state_panel(*s);
        if (silent_s > 1.0) text += "(no new tick for " + std::to_string(static_cast<int>(silent_s)) + " s)\n";
        if (tty) std::cout << "\033[H\033[2J";
        std::cout << text << (tty ? "" : "\n") << std::flush;
      }
      ++refreshes;
      std::this_thread::sleep_for(std::chrono::duration<double>(a->interval_s));
    }
    if (tty) std::cout << "\033[?25h";
    return static_cast<int>(kExitOk);
  };
  out.push_back(c);
}

}  // namespace tunesim::cli
