// `tunesim lcm-spy`: starts the stock lcm-spy (Java GUI) on the server's LCM URL with what it
// needs on its class path: lcm.jar, jchart2d.jar (Debian's liblcm-java does not pull it in;
// without it a channel's detail view throws NoClassDefFoundError and start-up prints class
// discovery errors) and the project's generated types jar, so every channel decodes by
// fingerprint. Debian's /usr/bin/lcm-spy wrapper is not used: it passes -Xincgc, which JDK 17
// refuses, and ignores CLASSPATH.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <vector>

#include "clients/cli/commands.hpp"
#include "clients/cli/output.hpp"
#include "sim_server/transport/lcm_bus.hpp"

#ifndef TUNESIM_TYPES_JAR
#define TUNESIM_TYPES_JAR ""
#endif

namespace tunesim::cli {
namespace {

// The generated types jar, found as the default data is (sim_server/config/data_path.hpp):
// <directory of the executable>/../share/tunesim/java/tunesim-types.jar in an installation
// (cmake --install), else the build tree's msgs/tunesim-types.jar this program was built with.
std::string default_types_jar() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::filesystem::path installed =
        exe.parent_path().parent_path() / "share" / "tunesim" / "java" / "tunesim-types.jar";
    if (std::filesystem::is_regular_file(installed, ec)) return installed.string();
  }
  return TUNESIM_TYPES_JAR;
}

}  // namespace

void add_lcm_spy_command(CLI::App& app, CommonOptions& o, Commands& out) {
  struct Args {
    std::string lcm_jar = "/usr/share/java/lcm.jar";
    std::string jchart2d_jar = "/usr/share/java/jchart2d.jar";
    std::string types_jar = default_types_jar();
    bool print_command = false;
  };
  auto a = std::make_shared<Args>();
  Command c;
  c.app = app.add_subcommand("lcm-spy", "Start the stock lcm-spy GUI on the server's LCM URL with the project's "
                                        "message types and jchart2d on its class path (needs a display)");
  c.app->add_option("--lcm-jar", a->lcm_jar, "lcm.jar (Debian package liblcm-java)")->capture_default_str();
  c.app->add_option("--jchart2d-jar", a->jchart2d_jar, "jchart2d.jar (Debian package libjchart2d-java)")
      ->capture_default_str();
  c.app->add_option("--types-jar", a->types_jar, "the generated message classes (installed as share/tunesim/java/tunesim-types.jar; "
                                          "built as build/msgs/tunesim-types.jar)")
      ->capture_default_str();
  c.app->add_flag("--print-command", a->print_command, "Print the java command line instead of running it");
  c.run = [&o, a] {
    const std::string cmd = "lcm-spy";
    if (std::string err = finish_common_options(o).message(); !err.empty()) return report_error(cmd, err, kExitUsage, o.json);
    if (o.transport != "lcm")
      return report_error(cmd, "transport = " + o.transport + ": lcm-spy only speaks LCM (use `tunesim spy --transport dds`)",
                          kExitUsage, o.json);
    const std::pair<const char*, const std::string*> jars[] = {
        {"--lcm-jar (install liblcm-java)", &a->lcm_jar},
        {"--jchart2d-jar (install libjchart2d-java)", &a->jchart2d_jar},
        {"--types-jar (build the project with a JDK present)", &a->types_jar}};
    for (const auto& [what, path] : jars) {
      std::error_code ec;
      if (path->empty() || !std::filesystem::is_regular_file(*path, ec))
        return report_error(cmd, "jar '" + *path + "' not found: " + what, kExitUsage, o.json);
    }
    const std::string url = o.lcm_url.empty() ? transport::default_lcm_url() : o.lcm_url;
    std::vector<std::string> args = {"java", "-Djava.net.preferIPv4Stack=true", "-cp",
                                     a->lcm_jar + ":" + a->jchart2d_jar + ":" + a->types_jar, "lcm.spy.Spy",
                                     "--lcm-url=" + url};
    if (a->print_command) {
      for (size_t i = 0; i < args.size(); ++i) std::cout << (i ? " " : "") << args[i];
      std::cout << "\n";
      return static_cast<int>(kExitOk);
    }
    std::vector<char*> argv;
    for (auto& s : args) argv.push_back(s.data());
    argv.push_back(nullptr);
    execvp("java", argv.data());
    return report_error(cmd, "cannot start java: " + std::string(std::strerror(errno)) + " (install default-jre)",
                        kExitFailed, o.json);
  };
  out.push_back(c);
}

}  // namespace tunesim::cli
