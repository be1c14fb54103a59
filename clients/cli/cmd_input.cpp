// `tunesim input`: send one driver input (any subset of values, plus events) and wait for the
// acknowledgement naming the tick that applied it.
#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>

#include "clients/cli/commands.hpp"
#include "clients/cli/output.hpp"

namespace tunesim::cli {

void add_input_command(CLI::App& app, CommonOptions& o, Commands& out) {
  struct Args {
    std::string throttle, brake, steer, handbrake;
    std::vector<std::string> events;
    bool no_wait = false;
    bool raw = false;
  };
  auto a = std::make_shared<Args>();
  Command c;
  c.app = app.add_subcommand("input", "Send a driver input; values are held until changed, events apply once");
  c.app->add_option("--throttle", a->throttle, "Throttle [0, 1]");
  c.app->add_option("--brake", a->brake, "Brake [0, 1]");
  c.app->add_option("--steer", a->steer, "Steering [-1, 1], positive steers left");
  c.app->add_option("--handbrake", a->handbrake, "Handbrake [0, 1]");
  c.app->add_option("--event", a->events, std::string("Input event(s): ") + event_names_help());
  c.app->add_flag("--no-wait", a->no_wait, "Do not wait for the acknowledgement");
  c.app->add_flag("--raw", a->raw, "Skip the client-side range check (the server validates anyway)");
  c.run = [&o, a] {
    const std::string cmd = "input";
    std::string err = finish_common_options(o).message();
    if (!err.empty()) return report_error(cmd, err, kExitUsage, o.json);
    InputSpec in;
    for (auto [key, value] : {std::pair<const char*, std::string*>{"throttle", &a->throttle},
                              {"brake", &a->brake}, {"steer", &a->steer}, {"handbrake", &a->handbrake}}) {
      if (value->empty()) continue;
      err = set_input_field(in, key, *value).message();
      if (!err.empty()) return report_error(cmd, err, kExitUsage, o.json);
    }
    for (const std::string& e : a->events) {
      err = set_input_field(in, "event", e).message();
      if (!err.empty()) return report_error(cmd, err, kExitUsage, o.json);
    }
    if (in.empty())
      return report_error(cmd, "nothing to send: give --throttle, --brake, --steer, --handbrake or --event",
                          kExitUsage, o.json);
    if (!a->raw) {
      err = validate_input_spec(in).message();
      if (!err.empty()) return report_error(cmd, err, kExitUsage, o.json);
    }
    int code = 0;
    auto client = connect_or_report(cmd, o, &code);
    if (!client) return code;
    auto ack = client->send_input(in, !a->no_wait);
    if (!ack) return report_error(cmd, ack.error().message, kExitTimeout, o.json);
    if (o.json) {
      nlohmann::json j{{"ok", ack->ok}, {"command", cmd}, {"seq", ack->seq}, {"attempts", ack->attempts}};
      if (!a->no_wait) {
        j["applied_tick"] = ack->applied_tick;
        j["latency_ms"] = ack->latency_ms;
      }
      if (!ack->ok) j["error"] = ack->error;
      std::cout << j.dump(2) << "\n";
    } else if (ack->ok) {
      if (a->no_wait) std::cout << "input: sent (seq " << ack->seq << ")\n";
      else std::cout << "input: applied at tick " << ack->applied_tick << " (seq " << ack->seq << ")\n";
    }
    if (!ack->ok) {
      std::cerr << "tunesim input: server rejected: " << ack->error << "\n";
      return static_cast<int>(kExitFailed);
    }
    return static_cast<int>(kExitOk);
  };
  out.push_back(c);
}

}  // namespace tunesim::cli
