#pragma once
// Cyclone DDS configuration for a host-local domain: loopback interface only, no multicast,
// unicast discovery to 127.0.0.1 over every participant index up to 120.
#include <string>

namespace tunesim::transport {

constexpr int kDefaultDdsDomain = 0;
constexpr int kMaxDdsDomain = 230;  // DDSI port mapping limit

std::string dds_loopback_config_xml();

}  // namespace tunesim::transport
