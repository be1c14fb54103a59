// attach_rtps_block on real loopback UDP sockets: a datagram whose RTPS header names a blocked
// participant never reaches the socket; another participant's, a datagram too short to be
// RTPS, and everything after the block is lifted do.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <iterator>
#include <vector>

#include "sim_server/transport/rtps_source_block.hpp"
#include "sim_server/transport/udp_sockets.hpp"

namespace tunesim::transport {
namespace {

struct Loopback {
  int rx = -1, tx = -1;
  sockaddr_in to{};
  Loopback() {
    rx = socket(AF_INET, SOCK_DGRAM, 0);
    tx = socket(AF_INET, SOCK_DGRAM, 0);
    to.sin_family = AF_INET;
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    bind(rx, reinterpret_cast<sockaddr*>(&to), sizeof to);
    socklen_t len = sizeof to;
    getsockname(rx, reinterpret_cast<sockaddr*>(&to), &len);
  }
  ~Loopback() {
    close(rx);
    close(tx);
  }
  void send(const std::vector<uint8_t>& d) {
    sendto(tx, d.data(), d.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  }
  bool received() {  // one datagram within 200 ms
    pollfd p{rx, POLLIN, 0};
    if (poll(&p, 1, 200) <= 0) return false;
    uint8_t buf[2048];
    return recv(rx, buf, sizeof buf, 0) >= 0;
  }
};

// An RTPS message header ("RTPS", version 2.1, vendor 1.16, prefix) and a few bytes of body.
std::vector<uint8_t> rtps_from(const GuidPrefix& p) {
  const uint8_t header[8] = {'R', 'T', 'P', 'S', 2, 1, 1, 16};
  const uint8_t body[8] = {0x15, 0x05, 0x04, 0x00, 1, 2, 3, 4};
  std::vector<uint8_t> d(sizeof header + p.size() + sizeof body);
  std::copy(std::begin(header), std::end(header), d.begin());
  std::copy(p.begin(), p.end(), d.begin() + sizeof header);
  std::copy(std::begin(body), std::end(body), d.begin() + sizeof header + p.size());
  return d;
}

GuidPrefix prefix(uint8_t first) {
  GuidPrefix p{};
  for (size_t i = 0; i < p.size(); ++i) p[i] = static_cast<uint8_t>(first + i);
  return p;
}

TEST(RtpsSourceBlock, DropsOnlyTheBlockedParticipantsDatagrams) {
  Loopback l;
  const GuidPrefix flooder = prefix(0x10), other = prefix(0x40);
  GuidPrefix near_miss = flooder;
  near_miss[11] ^= 1;  // the last byte differs: not the flooder
  ASSERT_EQ(attach_rtps_block({l.rx}, {flooder}).message(), "");
  l.send(rtps_from(flooder));
  EXPECT_FALSE(l.received()) << "the blocked participant's datagram reached the socket";
  l.send(rtps_from(other));
  EXPECT_TRUE(l.received());
  l.send(rtps_from(near_miss));
  EXPECT_TRUE(l.received());
  l.send({'R', 'T', 'P', 'S', 2, 1});  // too short to carry a prefix: not ours to judge
  EXPECT_TRUE(l.received());

  ASSERT_EQ(attach_rtps_block({l.rx}, {}).message(), "");  // lifted
  l.send(rtps_from(flooder));
  EXPECT_TRUE(l.received());
}

TEST(RtpsSourceBlock, ManyParticipantsAtOnceAndNoMore) {
  Loopback l;
  std::vector<GuidPrefix> blocked;
  for (size_t i = 0; i < kMaxBlockedParticipants; ++i) blocked.push_back(prefix(static_cast<uint8_t>(2 * i)));
  ASSERT_EQ(attach_rtps_block({l.rx}, blocked).message(), "");
  l.send(rtps_from(blocked.front()));
  EXPECT_FALSE(l.received());
  l.send(rtps_from(blocked.back()));
  EXPECT_FALSE(l.received());
  l.send(rtps_from(prefix(1)));
  EXPECT_TRUE(l.received());
  blocked.push_back(prefix(0xf0));
  const auto r = attach_rtps_block({l.rx}, blocked);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().field, "blocked");
  EXPECT_EQ(r.error().value, "65");
  EXPECT_EQ(r.error().range, "[0, 64]");
}

TEST(UdpSockets, ListsThisProcesssSocketsWithTheirPorts) {
  Loopback l;
  bool found = false;
  for (const UdpSocket& u : this_process_udp_sockets())
    found = found || (u.fd == l.rx && u.port == ntohs(l.to.sin_port));
  EXPECT_TRUE(found);
}

}  // namespace
}  // namespace tunesim::transport
