#pragma once
// Kernel-side channel filters for LCM's UDP multicast sockets. One multicast group carries every
// channel, so every socket on it receives every datagram: a client's socket receives an INPUT
// flood it never reads, and its acks drown in it. A classic BPF socket filter (SO_ATTACH_FILTER,
// no privilege needed) runs before the kernel queues a datagram and can match the channel name
// of an LCM short message (the bytes after its 8-byte header; lcm_datagram.hpp), so a socket
// keeps only what its owner reads. For UDP sockets the filter sees the datagram from its UDP
// header: LCM's bytes start at offset 8, the IPv4 source at SKF_NET_OFF + 12.
#include <linux/filter.h>
#include <sys/types.h>

#include <cstdint>
#include <string>
#include <vector>

#include "sim_server/util/result.hpp"

namespace tunesim::transport {

constexpr size_t kMaxBlockedSources = 64;

struct LcmFilterSpec {
  // Dropped first, whatever they carry: senders (IPv4 address, UDP port; host byte order).
  std::vector<std::pair<uint32_t, uint16_t>> blocked_sources;  // at most kMaxBlockedSources
  // Accept only IPv4 sources in 127.0.0.0/8, 0.0.0.0 or local_addresses (lcm_source_filter.hpp).
  bool local_sources_only = false;
  std::vector<uint32_t> local_addresses;  // host byte order, at most 200
  enum class Mode {
    kAcceptAll,     // channels ignored
    kKeepChannels,  // short messages on `channels` (none: nothing at all), fragments as below
    kDropChannels,  // everything but short messages on `channels`
  } mode = Mode::kAcceptAll;
  std::vector<std::string> channels;  // exact names, 1..63 chars
  // kKeepChannels: every fragment (a later fragment does not name its channel), or only
  // fragment 0 of a message on `channels` (a reader that refuses fragmented messages but counts
  // them).
  bool keep_all_fragments = true;
};

// The program; empty when the spec is invalid (a channel of 0 or > 63 chars, too many
// addresses, or a program longer than BPF_MAXINSNS).
std::vector<sock_filter> build_lcm_filter(const LcmFilterSpec& spec);
// Replaces fd's socket filter, or says why not.
Result<void> attach_lcm_filter(int fd, const LcmFilterSpec& spec);

}  // namespace tunesim::transport
