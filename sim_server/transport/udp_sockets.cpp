#include "sim_server/transport/udp_sockets.hpp"

#include <arpa/inet.h>
#include <dirent.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>

#include <cstdlib>

namespace tunesim::transport {

std::vector<UdpSocket> this_process_udp_sockets() {
  std::vector<UdpSocket> out;
  DIR* dir = opendir("/proc/self/fd");
  if (!dir) return out;
  while (dirent* e = readdir(dir)) {
    char* end = nullptr;
    const long fd = std::strtol(e->d_name, &end, 10);
    if (end == e->d_name || *end != '\0' || fd == dirfd(dir)) continue;
    int type = 0, domain = 0;
    socklen_t len = sizeof type;
    if (getsockopt(static_cast<int>(fd), SOL_SOCKET, SO_TYPE, &type, &len) != 0 || type != SOCK_DGRAM) continue;
    len = sizeof domain;
    if (getsockopt(static_cast<int>(fd), SOL_SOCKET, SO_DOMAIN, &domain, &len) != 0 || domain != AF_INET) continue;
    sockaddr_in local{};
    len = sizeof local;
    if (getsockname(static_cast<int>(fd), reinterpret_cast<sockaddr*>(&local), &len) != 0) continue;
    struct stat st {};
    if (fstat(static_cast<int>(fd), &st) != 0) continue;
    out.push_back(UdpSocket{static_cast<int>(fd), ntohs(local.sin_port), st.st_ino});
  }
  closedir(dir);
  return out;
}

std::vector<UdpSocket> udp_sockets_opened_since(const std::vector<UdpSocket>& before) {
  std::vector<UdpSocket> out;
  for (const UdpSocket& u : this_process_udp_sockets()) {
    bool old = false;
    for (const UdpSocket& b : before) old = old || b.inode == u.inode;
    if (!old) out.push_back(u);
  }
  return out;
}

}  // namespace tunesim::transport
