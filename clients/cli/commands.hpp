#pragma once
// Subcommand registration: each cmd_*.cpp adds its subcommands to the app and a run function
// that main() calls for the one the user chose. Run functions return the exit status.
#include <functional>
#include <string>
#include <vector>

#include "clients/cli/common_options.hpp"

namespace CLI {
class App;
}

namespace tunesim::cli {

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};
using Commands = std::vector<Command>;

void add_request_commands(CLI::App& app, CommonOptions& o, Commands& out);  // status, pause, ... load
void add_input_command(CLI::App& app, CommonOptions& o, Commands& out);
void add_watch_command(CLI::App& app, CommonOptions& o, Commands& out);
void add_spy_command(CLI::App& app, CommonOptions& o, Commands& out);
void add_lcm_spy_command(CLI::App& app, CommonOptions& o, Commands& out);
void add_frame_commands(CLI::App& app, CommonOptions& o, Commands& out);   // frame, frames
void add_script_command(CLI::App& app, CommonOptions& o, Commands& out);
void add_record_command(CLI::App& app, CommonOptions& o, Commands& out);   // MCAP of the live bus

}  // namespace tunesim::cli
