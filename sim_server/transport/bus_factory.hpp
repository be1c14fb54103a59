#pragma once
// Creates the Bus a server or client asked for on its command line (--transport lcm|dds,
// --lcm-url, --dds-domain, --dds-interface).
#include <memory>
#include <optional>
#include <string>

#include "sim_server/transport/auth.hpp"
#include "sim_server/transport/bus.hpp"

namespace tunesim::transport {

struct TransportOptions {
  std::string transport = "lcm";  // "lcm" or "dds"
  std::string lcm_url;            // empty = default_lcm_url()
  int dds_domain = 0;             // [0, 230]
  std::string dds_interface;      // DDS: empty = host-local; else join on this IPv4 interface
  std::optional<AuthKey> sign_key;  // set: every published message is signed (SigningBus)
  bool sign_ordered = true;       // clients: counters leave in order (see SigningBus)
  bool allow_remote = false;      // LCM: accept datagrams from other hosts (see LcmBus)
};

// Empty when valid; otherwise names the field, the value and the allowed values.
std::string validate_transport_options(const TransportOptions& o);
// nullptr with *error set when the options are invalid or the bus cannot be created.
std::unique_ptr<Bus> make_bus(const TransportOptions& o, std::string* error);

// A second bus on the same LCM URL that only publishes (signed like make_bus's), for large
// messages sent from low-priority threads: LCM holds one transmit lock per instance while it
// sends every fragment of a message, so a frame published on the main bus by a thread that gets
// no CPU would hold back the sim thread's next STATE. It never receives, so it adds no socket
// that gets a copy of the group's traffic. For DDS (per-writer locks): nullptr, no error.
std::unique_ptr<Bus> make_publisher_bus(const TransportOptions& o, std::string* error);

}  // namespace tunesim::transport
