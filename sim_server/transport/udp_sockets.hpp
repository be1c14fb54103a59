#pragma once
// The UDP sockets this process holds, found through /proc/self/fd: how the transports reach
// sockets that a library (LCM, Cyclone DDS) opened, to attach a socket filter to them.
#include <sys/types.h>

#include <cstdint>
#include <vector>

namespace tunesim::transport {

struct UdpSocket {
  int fd = -1;
  int port = 0;     // local port (getsockname)
  ino_t inode = 0;  // names the socket for its whole life: two listings taken around the
                    // creation of sockets tell which are new even if an fd number was reused
};

// AF_INET SOCK_DGRAM sockets of this process, in fd order.
std::vector<UdpSocket> this_process_udp_sockets();
// Those of this process's UDP sockets that are not in before (compared by inode).
std::vector<UdpSocket> udp_sockets_opened_since(const std::vector<UdpSocket>& before);

}  // namespace tunesim::transport
