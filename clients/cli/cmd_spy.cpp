// `tunesim spy`: an lcm-spy-style terminal monitor of one instance's traffic (or any pattern)
// on either transport: per channel type, count, Hz, jitter, bandwidth, undecodable count, and
// the decoded fields of the latest message of a chosen channel. Types are recognised by their
// LCM fingerprint in a schema model read from .lcm text (msgs/lcm_schema.hpp): tunesim's own
// schemas, embedded at build time, plus any other program's .lcm files given with --lcm-types,
// so one monitor shows every type on a shared bus without code generated for it.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>
#include <vector>

#include "clients/cli/commands.hpp"
#include "clients/cli/duration_text.hpp"
#include "clients/cli/output.hpp"
#include "clients/cli/signals.hpp"
#include "clients/cli/spy_stats.hpp"
#include "msgs/channels.hpp"
#include "msgs/lcm_schema.hpp"
#include "sim_server/transport/bus_factory.hpp"

namespace tunesim::cli {

namespace {
// Adds the .lcm files (a directory: every *.lcm in it, in name order) to schema; the error names
// the file and line.
std::string add_lcm_type_files(msgs::LcmSchema& schema, const std::vector<std::string>& paths) {
  namespace fs = std::filesystem;
  if (paths.empty()) return "";
  std::vector<fs::path> files;
  for (const std::string& p : paths) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      std::vector<fs::path> in_dir;
      for (const auto& e : fs::directory_iterator(p, ec))
        if (e.path().extension() == ".lcm") in_dir.push_back(e.path());
      if (in_dir.empty()) return "lcm-types = '" + p + "': a directory without .lcm files";
      std::sort(in_dir.begin(), in_dir.end());
      files.insert(files.end(), in_dir.begin(), in_dir.end());
    } else {
      files.emplace_back(p);
    }
  }
  for (const fs::path& f : files) {
    std::ifstream in(f, std::ios::binary);
    if (!in) return "lcm-types = '" + f.string() + "' cannot be read";
    std::stringstream text;
    text << in.rdbuf();
    if (std::string e = schema.add_text(text.str(), f.string()); !e.empty()) return "lcm-types: " + e;
  }
  if (std::string e = schema.finish(); !e.empty()) return "lcm-types: " + e;
  return "";
}
}  // namespace

void add_spy_command(CLI::App& app, CommonOptions& o, Commands& out) {
  struct Args {
    bool once = false;
    double duration_s = 2.0;
    double interval_s = 0.5;
    std::string pattern;
    std::string channel{tunesim::channels::kState};
    std::vector<std::string> lcm_types;
    bool all = false;
    bool no_detail = false;
    int64_t count = 0;
  };
  auto a = std::make_shared<Args>();
  Command c;
  c.app = app.add_subcommand("spy", "Monitor traffic like lcm-spy: per channel count, Hz, jitter, bandwidth, "
                                    "undecodable, and the latest decoded message of one channel. Decodes tunesim's "
                                    "types and, with --lcm-types, any other LCM type from its .lcm file");
  c.app->add_flag("--once", a->once, "Listen for --duration seconds, print one report and exit");
  c.app->add_option("--duration", a->duration_s, "Listening time for --once, seconds")->capture_default_str();
  c.app->add_option("--interval", a->interval_s, "Refresh interval of the live view, seconds")->capture_default_str();
  c.app->add_option("--channel", a->channel,
                    "Channel whose latest message is shown decoded: a full name or a short one (STATE, STATUS, ...)")
      ->capture_default_str();
  c.app->add_flag("--no-detail", a->no_detail, "Do not show a decoded message");
  c.app->add_option("--pattern", a->pattern, "Regex of channels to monitor (default TUNESIM/<instance>/.*)");
  c.app->add_flag("--all", a->all, "Monitor every channel on the bus (pattern .*)");
  c.app->add_option("--count", a->count, "Live view: stop after this many refreshes (0 = until Ctrl-C)");
  c.app->add_option("--lcm-types", a->lcm_types,
                    "LCM type definitions (.lcm files, or directories of them) of other programs on the bus: "
                    "their messages are named and decoded as well (repeatable)");
  c.run = [&o, a] {
    const std::string cmd = "spy";
    std::string err = finish_common_options(o).message();
    if (!err.empty()) return report_error(cmd, err, kExitUsage, o.json);
    if (a->duration_s <= 0 || a->duration_s > 3600)
      return report_error(cmd, "duration = " + decimal_text(a->duration_s) + " out of range (0, 3600] s", kExitUsage,
                          o.json);
    if (a->interval_s < 0.05 || a->interval_s > 60)
      return report_error(cmd, "interval = " + decimal_text(a->interval_s) + " out of range [0.05, 60] s",
                          kExitUsage, o.json);
    if (a->all && !a->pattern.empty())
      return report_error(cmd,
                          "--all and --pattern '" + a->pattern +
                              "' exclude each other: --all monitors every channel (pattern .*); give one of them",
                          kExitUsage, o.json);
    std::string pattern = a->all ? ".*" : a->pattern.empty() ? tunesim::channels::all_pattern(o.instance) : a->pattern;
    std::string detail = a->no_detail ? "" : a->channel;
    if (!detail.empty() && detail.find('/') == std::string::npos) detail = tunesim::channels::name(o.instance, detail);

    auto made = transport::make_bus(transport_options(o));  // spy only listens: it needs no key
    if (auto* e = made.if_error()) return report_error(cmd, e->message, kExitTransport, o.json);
    std::unique_ptr<transport::Bus> bus = std::move(*made);
    msgs::LcmSchema schema = msgs::tunesim_schema();
    err = add_lcm_type_files(schema, a->lcm_types);
    if (!err.empty()) return report_error(cmd, err, kExitUsage, o.json);
    std::mutex mutex;
    SpyStats stats;
    bus->subscribe_pattern(pattern, [&](const transport::ReceivedMessage& m) {
      std::string type;
      // Payloads can be large (frames): only decode fields of the detail channel.
      std::string channel(m.channel);
      Result<nlohmann::ordered_json> j = schema.decode(m.data, m.size, &type, 64);
      std::lock_guard<std::mutex> lock(mutex);
      if (j && channel != detail && !o.json) *j = nlohmann::ordered_json::object();  // keep memory small when not shown
      stats.add(channel, m.receive_time_ns, m.size, type, j ? &*j : nullptr, j ? std::string() : j.error().message);
    });
    err = bus->start().message();
    if (!err.empty()) return report_error(cmd, err, kExitTransport, o.json);
    install_stop_signals();

    auto header = [&]() {
      return "tunesim spy on " + bus->kind() + " " + bus->endpoint() + ", channels /" + pattern + "/";
    };
    const int64_t start_ns = transport::monotonic_ns();
    if (a->once) {
      while (!stop_requested() && transport::monotonic_ns() - start_ns < static_cast<int64_t>(a->duration_s * 1e9))
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      bus->stop();
      std::lock_guard<std::mutex> lock(mutex);
      stats.update(transport::monotonic_ns());
      bool any = !stats.channels().empty();
      if (o.json) {
        nlohmann::ordered_json j{{"ok", any},
                                 {"transport", bus->kind()},
                                 {"endpoint", bus->endpoint()},
                                 {"pattern", pattern},
                                 {"duration_s", a->duration_s},
                                 {"channels", stats.to_json(true)}};
        if (!any) j["error"] = "no messages received";
        std::cout << j.dump(2) << "\n";
      } else {
        std::cout << header() << ", " << a->duration_s << " s\n" << stats.to_text(detail);
      }
      if (!any) {
        std::cerr << "tunesim spy: no messages on /" << pattern << "/ within " << a->duration_s
                  << " s; is tunesim-server running on this transport?\n";
        return static_cast<int>(kExitTimeout);
      }
      return static_cast<int>(kExitOk);
    }
    const bool tty = !o.json && ::isatty(STDOUT_FILENO);
    if (tty) std::cout << "\033[?25l";  // hide the cursor while refreshing in place
    int64_t refreshes = 0;
    while (!stop_requested() && (a->count == 0 || refreshes < a->count)) {
      std::this_thread::sleep_for(std::chrono::duration<double>(a->interval_s));
      std::string text;
      {
        std::lock_guard<std::mutex> lock(mutex);
        stats.update(transport::monotonic_ns());
        if (o.json) text = nlohmann::ordered_json{{"t_s", (transport::monotonic_ns() - start_ns) * 1e-9},
                                                  {"channels", stats.to_json(false)}}.dump() + "\n";
        else text = header() + "   (Ctrl-C to quit)\n" + stats.to_text(detail);
      }
      if (tty) std::cout << "\033[H\033[2J";
      std::cout << text << std::flush;
      ++refreshes;
    }
    if (tty) std::cout << "\033[?25h";
    bus->stop();
    return static_cast<int>(kExitOk);
  };
  out.push_back(c);
}

}  // namespace tunesim::cli
