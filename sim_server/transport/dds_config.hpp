#pragma once
// Cyclone DDS configuration of the domain a bus joins when CYCLONEDDS_URI is not set:
// - host-local (the default): loopback interface only, no multicast, unicast discovery to
//   127.0.0.1 over every participant index up to 120. data/dds/cyclonedds-loopback.xml is the
//   same text, for third-party tools (CYCLONEDDS_URI=file://...; a test keeps them equal);
// - on a network interface (--dds-interface ADDRESS): that interface only, with Cyclone's
//   default multicast discovery, so processes on other hosts of that network find each other.
// Both let a deleted writer wait at most 100 ms (Cyclone's default: 1 s) for acknowledgements:
// every channel has a writer of its own, and a reader that left without acknowledging (a CLI
// that exits right after its reply) would otherwise hold a stopping daemon 1 s per writer.
#include <string>

#include "sim_server/util/result.hpp"

namespace tunesim::transport {

constexpr int kDefaultDdsDomain = 0;
constexpr int kMaxDdsDomain = 230;  // DDSI port mapping limit

std::string dds_loopback_config_xml();
std::string dds_interface_config_xml(const std::string& ipv4_address);

// Ok when address is a dotted IPv4 address; else names the option, the value and the form.
Result<void> validate_dds_interface(const std::string& address);

}  // namespace tunesim::transport
