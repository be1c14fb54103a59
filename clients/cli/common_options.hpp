#pragma once
// Options every subcommand shares: transport and endpoint, server instance, timeout, client id,
// output format. Registered on the top-level app (they may appear before or after the
// subcommand).
#include <string>

#include "msgs/channels.hpp"
#include "sim_server/transport/bus_factory.hpp"
#include "sim_server/util/result.hpp"

namespace CLI {
class App;
}

namespace tunesim::cli {

struct CommonOptions {
  std::string transport = "lcm";  // lcm | dds
  std::string lcm_url;            // empty: the transport's host-local default
  int dds_domain = 0;             // [0, 230]
  std::string dds_interface;      // DDS: empty = host-local; else join on this IPv4 interface
  std::string instance{tunesim::channels::kDefaultInstance};   // channel namespace TUNESIM/<instance>/...
  double timeout_s = 5.0;         // per request / wait, (0, 3600]
  double retry_interval_s = 0.1;  // first resend of an unanswered request; doubles up to 1 s
  std::string client_id;          // default tunesim-cli-<pid>
  bool json = false;              // machine-readable output on stdout
  std::string key_file;           // authentication key; empty = transport::default_key_path()
  bool insecure = false;          // send untagged, accept untagged (a server run with --insecure)
  bool allow_remote = false;      // LCM: accept datagrams from other hosts
};

void add_common_options(CLI::App& app, CommonOptions& o);
// Fills defaults (client id) and checks ranges; the error names field, value, range.
Result<void> finish_common_options(CommonOptions& o);
// The bus these options ask for (transport, endpoint, network use), without the signing key.
transport::TransportOptions transport_options(const CommonOptions& o);

}  // namespace tunesim::cli
