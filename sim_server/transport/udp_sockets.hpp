#pragma once
// The UDP sockets this process holds, found through /proc/self/fd: how the transports reach
// sockets that a library (LCM, Cyclone DDS) opened, to attach a socket filter to them.
#include <cstdint>
#include <vector>

namespace tunesim::transport {

struct UdpSocket {
  int fd = -1;
  int port = 0;  // local port (getsockname)
};

// AF_INET SOCK_DGRAM sockets of this process, in fd order.
std::vector<UdpSocket> this_process_udp_sockets();

}  // namespace tunesim::transport
