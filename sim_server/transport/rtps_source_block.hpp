#pragma once
// Kernel-side blocking of DDS participants, by the GUID prefix in the RTPS header (bytes 8-19
// of every RTPS datagram): a classic BPF socket filter on Cyclone DDS's receive sockets drops
// a blocked participant's datagrams before they queue, as the LCM control reader's filter
// does for a flooding (address, port). Why: Cyclone's receive thread carries every datagram
// it is sent, and a reliable reader that refuses a sample (full history) makes that thread
// sleep 10 ms and retry (q_receive.c, remote_on_delivery_failure_fastpath), which stalls every
// writer; so a flooder's excess can neither be refused inside DDS nor taken cheaply enough.
// Blocked, a flooder's reliable writer gets no acknowledgements and waits in dds_write.
#include <array>
#include <cstdint>
#include <vector>

#include "sim_server/util/result.hpp"

namespace tunesim::transport {

using GuidPrefix = std::array<uint8_t, 12>;

inline constexpr size_t kMaxBlockedParticipants = 64;

// Attaches to each fd a filter that drops RTPS datagrams whose header names one of blocked
// (at most kMaxBlockedParticipants) and accepts everything else; an empty list detaches it.
Result<void> attach_rtps_block(const std::vector<int>& fds, const std::vector<GuidPrefix>& blocked);

}  // namespace tunesim::transport
