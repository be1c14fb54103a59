#include "sim_server/transport/lcm_channel_filter.hpp"

#include "sim_server/transport/lcm_datagram.hpp"

#include <arpa/inet.h>
#include <errno.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <cstdlib>
#include <cstring>

namespace tunesim::transport {

namespace {
constexpr uint32_t kUdpHeaderBytes = 8;
constexpr uint32_t kAccept = 0xffffffffu;  // keep the whole datagram

sock_filter stmt(uint16_t code, uint32_t k) { return sock_filter{code, 0, 0, k}; }
sock_filter jump(uint16_t code, uint32_t k, uint8_t jt, uint8_t jf) { return sock_filter{code, jt, jf, k}; }

uint32_t be_word(const std::string& s, size_t at, size_t n) {  // n bytes of s + NUL padding, big-endian
  uint32_t w = 0;
  for (size_t i = 0; i < n; ++i) w = (w << 8) | (at + i < s.size() ? static_cast<uint8_t>(s[at + i]) : 0u);
  return w;
}

// "If this datagram is an LCM `magic` message on `channel` (whose name starts at LCM offset
// channel_at), return verdict"; otherwise fall through to the next block. Every failed test
// jumps to the end of the block, so no jump is longer than the block (< 40 instructions).
std::vector<sock_filter> channel_block(uint32_t magic, size_t channel_at, const std::string& channel, uint32_t verdict) {
  std::vector<sock_filter> b;
  std::vector<size_t> fixups;  // indices whose jf jumps to the end of the block
  auto test = [&](uint16_t code, uint32_t k) {
    fixups.push_back(b.size());
    b.push_back(jump(code, k, 0, 0));
  };
  const uint32_t base = kUdpHeaderBytes;
  const size_t with_nul = channel.size() + 1;
  b.push_back(stmt(BPF_LD | BPF_W | BPF_LEN, 0));
  test(BPF_JMP | BPF_JGE | BPF_K, static_cast<uint32_t>(base + channel_at + with_nul));
  b.push_back(stmt(BPF_LD | BPF_W | BPF_ABS, base));
  test(BPF_JMP | BPF_JEQ | BPF_K, magic);
  if (magic == kLcmFragmentMagic) {  // fragment number 0: the only one that names its channel
    b.push_back(stmt(BPF_LD | BPF_H | BPF_ABS, base + 16));
    test(BPF_JMP | BPF_JEQ | BPF_K, 0);
  }
  size_t at = 0;
  while (at < with_nul) {
    const size_t n = with_nul - at >= 4 ? 4 : (with_nul - at >= 2 ? 2 : 1);
    const uint16_t size = n == 4 ? BPF_W : (n == 2 ? BPF_H : BPF_B);
    b.push_back(stmt(BPF_LD | size | BPF_ABS, static_cast<uint32_t>(base + channel_at + at)));
    test(BPF_JMP | BPF_JEQ | BPF_K, be_word(channel, at, n));
    at += n;
  }
  b.push_back(stmt(BPF_RET | BPF_K, verdict));
  for (size_t i : fixups) b[i].jf = static_cast<uint8_t>(b.size() - i - 1);
  return b;
}

void append(std::vector<sock_filter>& to, const std::vector<sock_filter>& from) { to.insert(to.end(), from.begin(), from.end()); }
}  // namespace

std::vector<sock_filter> build_lcm_filter(const LcmFilterSpec& spec) {
  std::vector<sock_filter> prog;
  for (const auto& c : spec.channels)
    if (c.empty() || c.size() > kLcmMaxChannelChars) return {};
  if (spec.blocked_sources.size() > kMaxBlockedSources) return {};
  for (const auto& [addr, port] : spec.blocked_sources) {  // source address and UDP source port
    prog.push_back(stmt(BPF_LD | BPF_W | BPF_ABS, static_cast<uint32_t>(SKF_NET_OFF + 12)));
    prog.push_back(jump(BPF_JMP | BPF_JEQ | BPF_K, addr, 0, 3));
    prog.push_back(stmt(BPF_LD | BPF_H | BPF_ABS, 0));
    prog.push_back(jump(BPF_JMP | BPF_JEQ | BPF_K, port, 0, 1));
    prog.push_back(stmt(BPF_RET | BPF_K, 0));
  }
  if (spec.local_sources_only) {
    // The source check of lcm_source_filter.cpp, falling through to the channel part on success.
    std::vector<uint32_t> addrs = spec.local_addresses;
    if (addrs.size() > 200) return {};
    addrs.insert(addrs.begin(), 0u);
    const size_t n = addrs.size();
    prog.push_back(stmt(BPF_LD | BPF_W | BPF_ABS, static_cast<uint32_t>(SKF_NET_OFF + 12)));
    for (size_t i = 0; i < n; ++i)  // insn 1 + i; "source ok" is insn n + 4
      prog.push_back(jump(BPF_JMP | BPF_JEQ | BPF_K, addrs[i], static_cast<uint8_t>(n + 2 - i), 0));
    prog.push_back(stmt(BPF_ALU | BPF_AND | BPF_K, 0xff000000u));
    prog.push_back(jump(BPF_JMP | BPF_JEQ | BPF_K, 0x7f000000u, 1, 0));
    prog.push_back(stmt(BPF_RET | BPF_K, 0));
  }
  switch (spec.mode) {
    case LcmFilterSpec::Mode::kAcceptAll:
      prog.push_back(stmt(BPF_RET | BPF_K, kAccept));
      break;
    case LcmFilterSpec::Mode::kKeepChannels:
      for (const auto& c : spec.channels) {
        append(prog, channel_block(kLcmShortMagic, kLcmShortHeaderBytes, c, kAccept));
        if (!spec.keep_all_fragments) append(prog, channel_block(kLcmFragmentMagic, kLcmFragmentHeaderBytes, c, kAccept));
      }
      if (spec.keep_all_fragments && !spec.channels.empty()) {
        prog.push_back(stmt(BPF_LD | BPF_W | BPF_LEN, 0));
        prog.push_back(jump(BPF_JMP | BPF_JGE | BPF_K, kUdpHeaderBytes + 4, 0, 3));
        prog.push_back(stmt(BPF_LD | BPF_W | BPF_ABS, kUdpHeaderBytes));
        prog.push_back(jump(BPF_JMP | BPF_JEQ | BPF_K, kLcmFragmentMagic, 0, 1));
        prog.push_back(stmt(BPF_RET | BPF_K, kAccept));
      }
      prog.push_back(stmt(BPF_RET | BPF_K, 0));
      break;
    case LcmFilterSpec::Mode::kDropChannels:
      for (const auto& c : spec.channels) append(prog, channel_block(kLcmShortMagic, kLcmShortHeaderBytes, c, 0));
      prog.push_back(stmt(BPF_RET | BPF_K, kAccept));
      break;
  }
  if (prog.size() > BPF_MAXINSNS) return {};
  return prog;
}

Result<void> attach_lcm_filter(int fd, const LcmFilterSpec& spec) {
  std::vector<sock_filter> prog = build_lcm_filter(spec);
  if (prog.empty()) return error("invalid socket filter (a channel name of 0 or more than 63 chars?)");
  sock_fprog fprog{static_cast<unsigned short>(prog.size()), prog.data()};
  if (setsockopt(fd, SOL_SOCKET, SO_ATTACH_FILTER, &fprog, sizeof fprog) != 0)
    return error(std::string("SO_ATTACH_FILTER failed: ") + std::strerror(errno));
  return {};
}

}  // namespace tunesim::transport
