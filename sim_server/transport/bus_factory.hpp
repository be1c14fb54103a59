#pragma once
// Creates the Bus a server or client asked for on its command line (--transport lcm|dds,
// --lcm-url, --dds-domain, --dds-interface).
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sim_server/transport/auth.hpp"
#include "sim_server/transport/bus.hpp"
#include "sim_server/util/result.hpp"

namespace tunesim::transport {

struct TransportOptions {
  std::string transport = "lcm";  // "lcm" or "dds"
  std::string lcm_url;            // empty = default_lcm_url()
  int dds_domain = 0;             // [0, 230]
  std::string dds_interface;      // DDS: empty = host-local; else join on this IPv4 interface
  std::optional<AuthKey> sign_key;  // set: every published message is signed (SigningBus)
  bool sign_ordered = true;       // clients: counters leave in order (see SigningBus)
  bool allow_remote = false;      // LCM: accept datagrams from other hosts (see LcmBus)
  // Channels read by the batched, per-source rate-limited reader (LCM: LcmBusOptions; DDS: a
  // per-writer limit, DdsControlOptions) and where its drops are counted.
  std::vector<std::string> lcm_batched_channels;
  std::function<void(const std::string& reason, int64_t n)> on_transport_drop;
};

// The error names the field, the value and the allowed values.
Result<void> validate_transport_options(const TransportOptions& o);
// The bus (never null), or why the options are invalid or the bus cannot be created.
Result<std::unique_ptr<Bus>> make_bus(const TransportOptions& o);

}  // namespace tunesim::transport
