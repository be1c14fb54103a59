#include "clients/cli/common_options.hpp"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <sstream>

#include "sim_server/transport/auth.hpp"
#include "sim_server/transport/bus_factory.hpp"

namespace tunesim::cli {

void add_common_options(CLI::App& app, CommonOptions& o) {
  app.add_option("--transport", o.transport,
                 "Message transport: lcm or dds (typed DDS topics TUNESIM/<instance>/<CHANNEL>; for DDS tools on this "
                 "host: CYCLONEDDS_URI=file://$PWD/data/dds/cyclonedds-loopback.xml cyclonedds ls)")
      ->capture_default_str();
  app.add_option("--lcm-url", o.lcm_url,
                 "LCM URL (default host-local udpm://239.255.76.67:7667?ttl=0 with a 4 MB receive buffer: "
                 "this host only; a URL with ttl=1 reaches the local network and needs --allow-remote)");
  app.add_flag("--allow-remote", o.allow_remote, "LCM: also accept datagrams from other hosts (network use)");
  app.add_option("--key-file", o.key_file,
                 "authentication key shared with the server (default $XDG_CONFIG_HOME/tunesim/key or "
                 "~/.config/tunesim/key, which tunesim-server creates on this host; copy it for a remote server)");
  app.add_flag("--insecure", o.insecure,
               "send without authentication and accept untagged replies (for a server started with --insecure)");
  app.add_option("--dds-domain", o.dds_domain, "DDS domain id [0, 230]")->capture_default_str();
  app.add_option("--dds-interface", o.dds_interface,
                 "DDS: join the domain on this IPv4 interface address (network use, with the server's key file) "
                 "instead of this host only; CYCLONEDDS_URI, when set, overrides both");
  app.add_option("--instance", o.instance, "Server instance: channels are TUNESIM/<instance>/...")->capture_default_str();
  app.add_option("--timeout", o.timeout_s, "Seconds to wait for a reply or a state before failing")->capture_default_str();
  app.add_option("--client-id", o.client_id, "Client id sent with inputs and requests (default tunesim-cli-<pid>)");
  app.add_flag("--json", o.json, "Print results as JSON on stdout");
}

Result<void> finish_common_options(CommonOptions& o) {
  // The transport's own checks (transport, dds-domain, dds-interface, lcm-url), as the daemon's.
  if (auto valid = transport::validate_transport_options(transport_options(o)); !valid) return valid;
  if (!std::isfinite(o.timeout_s) || o.timeout_s <= 0 || o.timeout_s > 3600) {
    std::ostringstream v;
    v << o.timeout_s;
    return Error{"timeout = " + v.str() + " out of range (0, 3600] seconds", "timeout", v.str(), "(0, 3600] s"};
  }
  if (o.instance.empty() || o.instance.find('/') != std::string::npos)
    return Error{"instance = '" + o.instance + "' must be non-empty and contain no '/'", "instance", o.instance,
                 "non-empty, no '/'"};
  // Over DDS the first messages of a new participant are lost until discovery matches the
  // endpoints (tens of ms on loopback): resend sooner.
  if (o.transport == "dds") o.retry_interval_s = 0.05;
  if (!o.insecure && o.key_file.empty()) o.key_file = transport::default_key_path();
  if (o.client_id.empty()) o.client_id = "tunesim-cli-" + std::to_string(::getpid());
  if (o.client_id.size() > 64)
    return Error{"client-id = '" + o.client_id + "' is " + std::to_string(o.client_id.size()) + " chars, allowed [1, 64]",
                 "client-id", o.client_id, "[1, 64] characters"};
  return {};
}

transport::TransportOptions transport_options(const CommonOptions& o) {
  transport::TransportOptions t;
  t.transport = o.transport;
  t.lcm_url = o.lcm_url;
  t.dds_domain = o.dds_domain;
  t.dds_interface = o.dds_interface;
  t.allow_remote = o.allow_remote;
  return t;
}

}  // namespace tunesim::cli
