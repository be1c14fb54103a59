// Subcommands that are one request and one reply: status, pause, play, step, mode, reset,
// tune get/set, history, snapshot, revert, replay, takeover, clear-history, save, load, manoeuvre.
#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>

#include "clients/cli/commands.hpp"
#include "clients/cli/output.hpp"

namespace tunesim::cli {
namespace {

// Runs one request given as words (validated by parse_request_words) and prints the reply.
int run_words(const std::string& command, const std::vector<std::string>& words, CommonOptions& o) {
  std::string err = finish_common_options(o).message();
  if (!err.empty()) return report_error(command, err, kExitUsage, o.json);
  auto spec = parse_request_words(words);
  if (auto* e = spec.if_error()) return report_error(command, e->message, kExitUsage, o.json);
  int code = 0;
  auto client = connect_or_report(command, o, &code);
  if (!client) return code;
  auto reply = client->request(*spec);
  if (!reply) return report_error(command, reply.error().message, kExitTimeout, o.json);
  return print_reply(command, *reply, o.json);
}

// A subcommand with no arguments.
void simple(CLI::App& app, CommonOptions& o, Commands& out, const std::string& name, const std::string& word,
            const std::string& help) {
  Command c;
  c.app = app.add_subcommand(name, help);
  c.run = [&o, name, word] { return run_words(name, {word}, o); };
  out.push_back(c);
}

}  // namespace

void add_request_commands(CLI::App& app, CommonOptions& o, Commands& out) {
  simple(app, o, out, "status", "status", "Ask the server for its status (tick, rates, lateness, counters)");
  simple(app, o, out, "pause", "pause", "Pause the simulation (input events are still pre-processed)");
  simple(app, o, out, "play", "play", "Resume the simulation");
  simple(app, o, out, "reset", "reset", "Put the car back at the start pose, at rest");
  simple(app, o, out, "history", "history", "Recorded history: tick range, snapshot count, memory");
  simple(app, o, out, "snapshot", "snapshot", "Take a snapshot now");
  simple(app, o, out, "takeover", "takeover", "Stop replaying and continue live from the current tick");
  simple(app, o, out, "clear-history", "clear-history", "Drop the recorded history");

  {
    auto count = std::make_shared<std::string>();
    Command c;
    c.app = app.add_subcommand("step", "While paused, simulate N more ticks (pauses first if playing)");
    c.app->add_option("N", *count, "Ticks to simulate, [1, 1000000]")->required();
    c.run = [&o, count] { return run_words("step", {"step", *count}, o); };
    out.push_back(c);
  }
  {
    auto args = std::make_shared<std::vector<std::string>>();
    Command c;
    c.app = app.add_subcommand("mode", "Run mode: realtime | max | factor X (X in [0.01, 100])");
    c.app->add_option("MODE", *args, "realtime, max, or factor X")->required()->expected(1, 2);
    c.run = [&o, args] {
      std::vector<std::string> w{"mode"};
      w.insert(w.end(), args->begin(), args->end());
      return run_words("mode", w, o);
    };
    out.push_back(c);
  }
  {
    auto tick = std::make_shared<std::string>();
    Command c;
    c.app = app.add_subcommand("revert", "Revert the world to the snapshot at or before TICK");
    c.app->add_option("TICK", *tick, "Tick >= 0")->required();
    c.run = [&o, tick] { return run_words("revert", {"revert", *tick}, o); };
    out.push_back(c);
  }
  {
    auto range = std::make_shared<std::vector<std::string>>();
    Command c;
    c.app = app.add_subcommand("replay", "Replay recorded inputs from FROM (default current) to TO (default end)");
    c.app->add_option("RANGE", *range, "[FROM [TO]] ticks; -1 = current / end")->expected(0, 2);
    c.run = [&o, range] {
      std::vector<std::string> w{"replay"};
      w.insert(w.end(), range->begin(), range->end());
      return run_words("replay", w, o);
    };
    out.push_back(c);
  }
  for (const char* name : {"save", "load"}) {
    auto file = std::make_shared<std::string>();
    Command c;
    c.app = app.add_subcommand(name, std::string(name) == std::string("save")
                                         ? "Save the recorded session as NAME in the server's data directory"
                                         : "Load the replay file NAME from the server's data directory and verify it while replaying");
    c.app->add_option("NAME", *file, "Replay file name inside the server's data directory (--data-dir of tunesim-server)")
        ->required();
    auto overwrite = std::make_shared<bool>(false);
    if (std::string(name) == "save") c.app->add_flag("--overwrite", *overwrite, "Replace an existing file of that name");
    std::string n = name;
    c.run = [&o, file, n, overwrite] {
      std::vector<std::string> w{n, *file};
      if (*overwrite) w.push_back("--overwrite");
      return run_words(n, w, o);
    };
    out.push_back(c);
  }
  {
    auto name = std::make_shared<std::string>();
    Command c;
    c.app = app.add_subcommand("manoeuvre", "Run a manoeuvre for the tuning in force on a copy of the server's world "
                                            "(the live simulation goes on) and print its metrics");
    c.app->add_option("NAME", *name, "settle, bump, banked_hairpin, launch, braking, step_steer, lap (data/manoeuvres)")->required();
    c.run = [&o, name] { return run_words("manoeuvre", {"manoeuvre", *name}, o); };
    out.push_back(c);
  }
  {
    // tune get | tune set FILE | tune set key=value ...
    CLI::App* tune = app.add_subcommand("tune", "Get or set the tuning (designer parameters)");
    tune->require_subcommand(1);
    Command get;
    get.app = tune->add_subcommand("get", "Print the tuning in force (designer TOML and derived parameters)");
    get.run = [&o] { return run_words("tune get", {"tune-get"}, o); };
    out.push_back(get);
    auto args = std::make_shared<std::vector<std::string>>();
    Command set;
    set.app = tune->add_subcommand("set", "Set the tuning from a TOML FILE, or change keys: key=value ...");
    set.app->add_option("ARGS", *args, "A designer tuning TOML file, or key=value pairs")->required();
    set.run = [&o, args] {
      bool pairs = (*args)[0].find('=') != std::string::npos;
      if (!pairs && args->size() != 1)
        return report_error("tune set", "expected one FILE or key=value pairs, got " + std::to_string(args->size()) +
                                            " arguments",
                            kExitUsage, o.json);
      std::vector<std::string> w{pairs ? "tune" : "tune-file"};
      w.insert(w.end(), args->begin(), args->end());
      return run_words("tune set", w, o);
    };
    out.push_back(set);
  }
}

}  // namespace tunesim::cli
