// `tunesim`: the command-line client of tunesim-server. See clients/cli/README.md.
#include <CLI/CLI.hpp>
#include <iostream>

#include "clients/cli/commands.hpp"
#include "clients/cli/output.hpp"

int main(int argc, char** argv) {
  using namespace tunesim::cli;
  CLI::App app{"tunesim: drive, watch, retune, record/replay and fetch frames from a tunesim-server"};
  app.require_subcommand(1);
  app.fallthrough();
  CommonOptions opts;
  add_common_options(app, opts);
  Commands commands;
  add_request_commands(app, opts, commands);
  add_input_command(app, opts, commands);
  add_watch_command(app, opts, commands);
  add_spy_command(app, opts, commands);
  add_lcm_spy_command(app, opts, commands);
  add_frame_commands(app, opts, commands);
  add_script_command(app, opts, commands);
  add_record_command(app, opts, commands);
  app.footer(
      "Exit status: 0 ok, 1 the server answered with an error or a check failed, 2 bad command line or value, "
      "3 timeout, 4 transport error.");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    int rc = app.exit(e);
    return rc == 0 ? 0 : kExitUsage;
  }
  for (const Command& c : commands)
    if (c.app->parsed()) {
      try {
        return c.run();
      } catch (const std::exception& e) {
        return report_error(c.app->get_name(), e.what(), kExitFailed, opts.json);
      }
    }
  std::cerr << app.help();
  return kExitUsage;
}
