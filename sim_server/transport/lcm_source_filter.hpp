#pragma once
// Host-local reception for LCM's UDP multicast provider. LCM binds its receive socket to the
// group's port on every interface, so a unicast datagram from another host to this host's
// address reaches it. restrict_lcm_to_local_sources() finds that socket (the AF_INET UDP
// socket of this process bound to the URL's port, via /proc/self/fd and getsockname) and
// attaches a classic BPF socket filter that accepts only IPv4 sources that are addresses of
// this host: 127.0.0.0/8, the interface addresses getifaddrs() reports at that moment, and
// 0.0.0.0 (local multicast on a loopback-only route; the kernel drops it from other hosts).
#include <cstdint>
#include <string>
#include <vector>

#include "sim_server/util/result.hpp"

namespace tunesim::transport {

// Port of a udpm:// URL (default 7667); -1 for other providers or an unparsable port.
int udpm_url_port(const std::string& url);
// Group address of a udpm:// URL in host byte order; 0 for other providers or a bad address.
uint32_t udpm_url_group(const std::string& url);
// 1 for udpm:// URLs whose ttl parameter is > 0 (they send beyond this host), else 0.
bool udpm_url_leaves_host(const std::string& url);

// This host's IPv4 interface addresses in host byte order (loopback range not included).
std::vector<uint32_t> local_ipv4_addresses();

// Attaches the filter to every matching socket (at least one), or says why not.
Result<void> restrict_lcm_to_local_sources(int port);

}  // namespace tunesim::transport
