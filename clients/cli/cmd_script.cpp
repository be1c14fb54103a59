// `tunesim script FILE`: plays a timeline of tick-stamped inputs, requests, waits and
// closed-loop drive steps (format: clients/scripts/README.md) and prints what happened.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <memory>

#include "clients/cli/commands.hpp"
#include "clients/cli/output.hpp"
#include "clients/cli/script_runner.hpp"
#include "clients/cli/signals.hpp"

namespace tunesim::cli {

void add_script_command(CLI::App& app, CommonOptions& o, Commands& out) {
  struct Args {
    std::string file;
    std::string track;
    bool check = false;
    double drive_timeout_s = 600;
  };
  auto a = std::make_shared<Args>();
  Command c;
  c.app = app.add_subcommand("script", "Play a script of tick-stamped inputs, requests, waits and closed-loop "
                                       "driving (format: clients/scripts/README.md)");
  c.app->add_option("FILE", a->file, "Script file")->required();
  c.app->add_option("--track", a->track, "Track file for drive steps (overrides the script's 'track' line)");
  c.app->add_option("--drive-timeout", a->drive_timeout_s, "Default time limit of a drive step, seconds")
      ->capture_default_str();
  c.app->add_flag("--check", a->check, "Only parse and validate the script; send nothing");
  c.run = [&o, a] {
    const std::string cmd = "script";
    std::string err = finish_common_options(o).message();
    if (!err.empty()) return report_error(cmd, err, kExitUsage, o.json);
    auto script = load_script(a->file);
    if (auto* e = script.if_error()) return report_error(cmd, e->message, kExitUsage, o.json);
    if (a->check) {
      if (o.json)
        std::cout << nlohmann::json{{"ok", true}, {"command", cmd}, {"file", a->file}, {"steps", script->steps.size()}}
                         .dump(2)
                  << "\n";
      else
        std::cout << a->file << ": " << script->steps.size() << " steps, ok\n";
      return static_cast<int>(kExitOk);
    }
    int code = 0;
    auto client = connect_or_report(cmd, o, &code);
    if (!client) return code;
    install_stop_signals();
    ScriptRunOptions ro;
    ro.track_override = a->track;
    std::filesystem::path dir = std::filesystem::path(a->file).parent_path();
    ro.script_dir = dir.empty() ? "." : dir.string();
    ro.echo = !o.json;
    ro.drive_timeout_s = a->drive_timeout_s;
    ScriptRunResult r = run_script(*script, *client, ro);
    if (o.json) {
      nlohmann::json j{{"ok", r.ok},           {"command", cmd},           {"file", a->file},
                       {"origin_tick", r.origin_tick}, {"end_tick", r.end_tick}, {"steps", r.steps},
                       {"summaries", r.summaries}};
      if (!r.ok) j["error"] = r.error;
      std::cout << j.dump(2) << "\n";
    }
    if (!r.ok) {
      std::cerr << "tunesim script: " << r.error << "\n";
      return r.exit_code == 0 ? static_cast<int>(kExitFailed) : r.exit_code;
    }
    return static_cast<int>(kExitOk);
  };
  out.push_back(c);
}

}  // namespace tunesim::cli
