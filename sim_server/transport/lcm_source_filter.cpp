#include "sim_server/transport/lcm_source_filter.hpp"

#include <arpa/inet.h>
#include <errno.h>
#include <ifaddrs.h>
#include <linux/filter.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <cstdlib>
#include <cstring>

#include "sim_server/transport/udp_sockets.hpp"

namespace tunesim::transport {

namespace {
constexpr size_t kMaxFilterAddresses = 200;  // BPF jump offsets are 8 bits

std::string url_query_value(const std::string& url, const std::string& key) {
  const size_t q = url.find('?');
  if (q == std::string::npos) return "";
  size_t pos = q + 1;
  while (pos <= url.size()) {
    size_t end = url.find('&', pos);
    if (end == std::string::npos) end = url.size();
    const std::string kv = url.substr(pos, end - pos);
    if (kv.rfind(key + "=", 0) == 0) return kv.substr(key.size() + 1);
    pos = end + 1;
  }
  return "";
}

sock_filter stmt(uint16_t code, uint32_t k) { return sock_filter{code, 0, 0, k}; }
sock_filter jump(uint16_t code, uint32_t k, uint8_t jt, uint8_t jf) { return sock_filter{code, jt, jf, k}; }
}  // namespace

int udpm_url_port(const std::string& url) {
  if (url.rfind("udpm://", 0) != 0) return -1;
  const std::string rest = url.substr(7, url.find('?') == std::string::npos ? std::string::npos : url.find('?') - 7);
  const size_t colon = rest.rfind(':');
  if (colon == std::string::npos) return 7667;
  char* end = nullptr;
  const long port = std::strtol(rest.c_str() + colon + 1, &end, 10);
  if (end == rest.c_str() + colon + 1 || *end != '\0' || port < 1 || port > 65535) return -1;
  return static_cast<int>(port);
}

uint32_t udpm_url_group(const std::string& url) {
  if (url.rfind("udpm://", 0) != 0) return 0;
  const size_t end = url.find_first_of(":?", 7);
  const std::string host = url.substr(7, end == std::string::npos ? std::string::npos : end - 7);
  in_addr a{};
  if (inet_pton(AF_INET, host.c_str(), &a) != 1) return 0;
  return ntohl(a.s_addr);
}

bool udpm_url_leaves_host(const std::string& url) {
  if (url.rfind("udpm://", 0) != 0) return false;
  const std::string ttl = url_query_value(url, "ttl");
  return !ttl.empty() && std::atoi(ttl.c_str()) > 0;
}

std::vector<uint32_t> local_ipv4_addresses() {
  std::vector<uint32_t> out;
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return out;
  for (ifaddrs* a = list; a; a = a->ifa_next) {
    if (!a->ifa_addr || a->ifa_addr->sa_family != AF_INET) continue;
    const uint32_t addr = ntohl(reinterpret_cast<const sockaddr_in*>(a->ifa_addr)->sin_addr.s_addr);
    if ((addr >> 24) == 127) continue;  // covered by the loopback range
    bool seen = false;
    for (uint32_t x : out) seen = seen || x == addr;
    if (!seen && out.size() < kMaxFilterAddresses) out.push_back(addr);
  }
  freeifaddrs(list);
  return out;
}

Result<void> restrict_lcm_to_local_sources(int port) {
  // Accept if the IPv4 source (network header offset 12) is one of ours or in 127.0.0.0/8.
  // 0.0.0.0 too: multicast sent on a loopback-only route leaves with no source address, and
  // the kernel drops such a source arriving from any real interface (martian), so only this
  // host can produce it.
  std::vector<uint32_t> addrs = local_ipv4_addresses();
  addrs.insert(addrs.begin(), 0u);
  const size_t n = addrs.size();
  std::vector<sock_filter> prog;
  prog.push_back(stmt(BPF_LD | BPF_W | BPF_ABS, static_cast<uint32_t>(SKF_NET_OFF + 12)));
  for (size_t i = 0; i < n; ++i)  // insn 1 + i; accept is insn n + 4
    prog.push_back(jump(BPF_JMP | BPF_JEQ | BPF_K, addrs[i], static_cast<uint8_t>(n + 2 - i), 0));
  prog.push_back(stmt(BPF_ALU | BPF_AND | BPF_K, 0xff000000u));
  prog.push_back(jump(BPF_JMP | BPF_JEQ | BPF_K, 0x7f000000u, 1, 0));
  prog.push_back(stmt(BPF_RET | BPF_K, 0));            // drop
  prog.push_back(stmt(BPF_RET | BPF_K, 0xffffffffu));  // accept whole datagram
  sock_fprog fprog{static_cast<unsigned short>(prog.size()), prog.data()};

  int attached = 0;
  std::string error;
  for (const UdpSocket& u : this_process_udp_sockets()) {
    if (u.port != port) continue;
    if (setsockopt(u.fd, SOL_SOCKET, SO_ATTACH_FILTER, &fprog, sizeof fprog) == 0)
      ++attached;
    else
      error = std::string("SO_ATTACH_FILTER failed: ") + std::strerror(errno);
  }
  if (attached > 0) return {};
  return tunesim::error(error.empty() ? "no UDP socket bound to port " + std::to_string(port) + " found" : error);
}

}  // namespace tunesim::transport
