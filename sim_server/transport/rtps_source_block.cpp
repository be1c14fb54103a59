#include "sim_server/transport/rtps_source_block.hpp"

#include <linux/filter.h>
#include <sys/socket.h>

#include <cerrno>
#include <cstring>
#include <string>

namespace tunesim::transport {

namespace {
constexpr uint32_t kUdpHeaderBytes = 8;   // a UDP socket's filter sees the UDP header first
constexpr uint32_t kPrefixOffset = 8;     // "RTPS", version, vendor id, then the GUID prefix
constexpr uint32_t kAccept = 0xffffffffu;

sock_filter stmt(uint16_t code, uint32_t k) { return sock_filter{code, 0, 0, k}; }
sock_filter jump(uint16_t code, uint32_t k, uint8_t jt, uint8_t jf) { return sock_filter{code, jt, jf, k}; }
uint32_t word(const GuidPrefix& p, size_t i) {  // big-endian, as BPF_LD loads it
  return (uint32_t{p[i]} << 24) | (uint32_t{p[i + 1]} << 16) | (uint32_t{p[i + 2]} << 8) | p[i + 3];
}
}  // namespace

Result<void> attach_rtps_block(const std::vector<int>& fds, const std::vector<GuidPrefix>& blocked) {
  if (blocked.size() > kMaxBlockedParticipants)
    return Error{"rtps block: " + std::to_string(blocked.size()) + " participants, at most " +
                     std::to_string(kMaxBlockedParticipants),
                 "blocked", std::to_string(blocked.size()), "[0, " + std::to_string(kMaxBlockedParticipants) + "]"};
  std::vector<sock_filter> prog;
  if (!blocked.empty()) {
    const uint32_t at = kUdpHeaderBytes + kPrefixOffset;
    prog.push_back(stmt(BPF_LD | BPF_W | BPF_LEN, 0));  // shorter than a header: not RTPS, accept
    prog.push_back(jump(BPF_JMP | BPF_JGE | BPF_K, at + 12, 1, 0));
    prog.push_back(stmt(BPF_RET | BPF_K, kAccept));
    for (const GuidPrefix& p : blocked) {  // 7 instructions; a mismatch jumps to the next block
      prog.push_back(stmt(BPF_LD | BPF_W | BPF_ABS, at));
      prog.push_back(jump(BPF_JMP | BPF_JEQ | BPF_K, word(p, 0), 0, 5));
      prog.push_back(stmt(BPF_LD | BPF_W | BPF_ABS, at + 4));
      prog.push_back(jump(BPF_JMP | BPF_JEQ | BPF_K, word(p, 4), 0, 3));
      prog.push_back(stmt(BPF_LD | BPF_W | BPF_ABS, at + 8));
      prog.push_back(jump(BPF_JMP | BPF_JEQ | BPF_K, word(p, 8), 0, 1));
      prog.push_back(stmt(BPF_RET | BPF_K, 0));  // drop
    }
    prog.push_back(stmt(BPF_RET | BPF_K, kAccept));
  }
  sock_fprog fprog{static_cast<unsigned short>(prog.size()), prog.data()};
  std::string failed;
  const int unused = 0;  // SO_DETACH_FILTER takes no value, but the kernel wants an int's length
  for (int fd : fds) {
    const int rc = blocked.empty() ? setsockopt(fd, SOL_SOCKET, SO_DETACH_FILTER, &unused, sizeof unused)
                                   : setsockopt(fd, SOL_SOCKET, SO_ATTACH_FILTER, &fprog, sizeof fprog);
    if (rc != 0 && !(blocked.empty() && errno == ENOENT)) failed = std::strerror(errno);
  }
  if (!failed.empty()) return error("rtps block: socket filter failed: " + failed);
  return {};
}

}  // namespace tunesim::transport
