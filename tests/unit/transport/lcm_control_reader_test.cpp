// The LCM receive-side levers against a flood, over real sockets with LCM's own publisher:
// the datagram header parser, the kernel channel filters (what a socket queues, read back from
// the socket itself and from the kernel's per-socket drop count), the batched control reader
// (payload bytes, order, fragments refused and counted, garbage never delivered, the per-source
// rate limit) and LcmBus routing its batched channels to that reader. Ports 7930-7939.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <lcm/lcm.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "sim_server/transport/lcm_bus.hpp"
#include "sim_server/transport/lcm_channel_filter.hpp"
#include "sim_server/transport/lcm_control_reader.hpp"
#include "sim_server/transport/lcm_datagram.hpp"
#include "sim_server/transport/lcm_source_filter.hpp"
#include "sim_server/transport/udp_sockets.hpp"

namespace tunesim::transport {
namespace {

using namespace std::chrono_literals;
constexpr uint32_t kGroup = 0xefff4c43;  // 239.255.76.67

std::vector<uint8_t> bytes_of(const std::string& s) { return std::vector<uint8_t>(s.begin(), s.end()); }

std::vector<uint8_t> short_datagram(const std::string& channel, const std::vector<uint8_t>& payload, uint32_t seq = 7) {
  std::string d = std::string("LC02") + '\0' + '\0' + '\0' + static_cast<char>(seq) + channel + '\0';
  std::vector<uint8_t> out(d.begin(), d.end());
  for (uint8_t b : payload) out.push_back(b);
  return out;
}

TEST(LcmDatagram, ParsesShortMessagesAndFragmentsAndRefusesTheRest) {
  const auto s = short_datagram("TUNESIM/sim/INPUT", {1, 2, 3}, 9);
  LcmDatagram d = parse_lcm_datagram(s.data(), s.size());
  ASSERT_EQ(d.kind, LcmDatagram::Kind::kShort);
  EXPECT_EQ(d.seq, 9u);
  EXPECT_EQ(d.channel, "TUNESIM/sim/INPUT");
  ASSERT_EQ(d.payload_size, 3u);
  EXPECT_EQ(d.payload[2], 3);
  // Fragment 1 of 3 (no channel), then fragment 0 (with its channel): 20-byte header.
  std::vector<uint8_t> f = {0x4c, 0x43, 0x30, 0x33, 0, 0, 0, 1, 0, 1, 0, 0, 0, 0, 0x10, 0, 0, 1, 0, 3, 0xaa};
  d = parse_lcm_datagram(f.data(), f.size());
  ASSERT_EQ(d.kind, LcmDatagram::Kind::kFragment);
  EXPECT_EQ(d.message_size, 65536u);
  EXPECT_EQ(d.fragment_no, 1);
  EXPECT_EQ(d.fragment_count, 3);
  EXPECT_TRUE(d.channel.empty());
  EXPECT_EQ(d.payload_size, 1u);
  f[17] = 0;
  f.insert(f.begin() + 20, {'A', 0});
  d = parse_lcm_datagram(f.data(), f.size());
  ASSERT_EQ(d.kind, LcmDatagram::Kind::kFragment);
  EXPECT_EQ(d.channel, "A");
  EXPECT_EQ(d.payload_size, 1u);
  // Refused: wrong magic, cut header, no NUL, empty channel, 64-char channel, fragment >= count.
  auto bad = s;
  bad[3] = 0x31;
  EXPECT_EQ(parse_lcm_datagram(bad.data(), bad.size()).kind, LcmDatagram::Kind::kNotLcm);
  EXPECT_EQ(parse_lcm_datagram(s.data(), 7).kind, LcmDatagram::Kind::kNotLcm);
  EXPECT_EQ(parse_lcm_datagram(s.data(), 8 + 17).kind, LcmDatagram::Kind::kNotLcm);  // NUL cut off
  const auto empty = short_datagram("", {1});
  EXPECT_EQ(parse_lcm_datagram(empty.data(), empty.size()).kind, LcmDatagram::Kind::kNotLcm);
  const auto ok63 = short_datagram(std::string(63, 'c'), {});
  EXPECT_EQ(parse_lcm_datagram(ok63.data(), ok63.size()).kind, LcmDatagram::Kind::kShort);
  const auto long64 = short_datagram(std::string(64, 'c'), {});
  EXPECT_EQ(parse_lcm_datagram(long64.data(), long64.size()).kind, LcmDatagram::Kind::kNotLcm);
  std::vector<uint8_t> g = {0x4c, 0x43, 0x30, 0x33, 0, 0, 0, 1, 0, 1, 0, 0, 0, 0, 0, 0, 0, 3, 0, 3, 0xaa};
  EXPECT_EQ(parse_lcm_datagram(g.data(), g.size()).kind, LcmDatagram::Kind::kNotLcm);
}

// A plain UDP socket on the group and port, as LCM opens its own.
int group_socket(int port) {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  const int one = 1;
  setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  // Room for both 100 kB messages: on a host whose multicast leaves by a 1500-byte-MTU interface
  // they arrive as IP fragments, whose buffers count far beyond their bytes against the default.
  const int rcvbuf = 4 << 20;
  if (setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &rcvbuf, sizeof rcvbuf) != 0)
    setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  EXPECT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ip_mreq m{};
  m.imr_multiaddr.s_addr = htonl(kGroup);
  EXPECT_EQ(setsockopt(fd, IPPROTO_IP, IP_ADD_MEMBERSHIP, &m, sizeof m), 0);
  return fd;
}

void send_raw(int port, const std::vector<uint8_t>& d) {
  const int fd = socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(kGroup);
  ASSERT_EQ(sendto(fd, d.data(), d.size(), 0, reinterpret_cast<sockaddr*>(&a), sizeof a), static_cast<ssize_t>(d.size()));
  close(fd);
}

// Every datagram queued on fd now, parsed: (kind, channel or "", fragment number).
std::vector<std::string> drain(int fd) {
  std::this_thread::sleep_for(100ms);  // loopback delivery is immediate; a margin for a loaded host
  std::vector<std::string> out;
  std::vector<uint8_t> buf(65536);
  while (true) {
    const ssize_t n = recv(fd, buf.data(), buf.size(), MSG_DONTWAIT);
    if (n < 0) break;
    const LcmDatagram d = parse_lcm_datagram(buf.data(), static_cast<size_t>(n));
    if (d.kind == LcmDatagram::Kind::kShort) out.push_back("short " + std::string(d.channel));
    else if (d.kind == LcmDatagram::Kind::kFragment) out.push_back("frag" + std::to_string(d.fragment_no) + " " + std::string(d.channel));
    else out.push_back("garbage");
  }
  return out;
}

// Publishes through LCM itself: short messages on A, AB, T/ and B, a 100 kB message on A and
// on B (LCM fragments them: 2 fragments each), then garbage.
void publish_mix(int port) {
  lcm_t* lcm = lcm_create(lcm_url_for_port(port).c_str());
  ASSERT_NE(lcm, nullptr);
  const std::vector<uint8_t> small(40, 1), big(100000, 2);
  for (const char* ch : {"T/A", "T/AB", "T/", "T/B"}) lcm_publish(lcm, ch, small.data(), small.size());
  lcm_publish(lcm, "T/A", big.data(), big.size());
  lcm_publish(lcm, "T/B", big.data(), big.size());
  lcm_destroy(lcm);
  send_raw(port, bytes_of("garbage that is not LCM"));
  send_raw(port, {0x4c, 0x43});
}

TEST(LcmChannelFilter, KeepsOnlyTheChannelsItNames) {
  const int port = 7930;
  const int keep = group_socket(port), keep_first = group_socket(port), drop = group_socket(port), all = group_socket(port);
  LcmFilterSpec spec;
  spec.local_sources_only = true;
  // A host with a network interface sends multicast from that interface's address, as LcmBus knows.
  spec.local_addresses = local_ipv4_addresses();
  spec.mode = LcmFilterSpec::Mode::kKeepChannels;
  spec.channels = {"T/A"};
  ASSERT_TRUE(attach_lcm_filter(keep, spec).ok());
  spec.keep_all_fragments = false;
  ASSERT_TRUE(attach_lcm_filter(keep_first, spec).ok());
  spec.mode = LcmFilterSpec::Mode::kDropChannels;
  ASSERT_TRUE(attach_lcm_filter(drop, spec).ok());
  publish_mix(port);
  // "T/AB" and "T/" must not pass as "T/A": the NUL after the name is compared too.
  EXPECT_EQ(drain(keep), (std::vector<std::string>{"short T/A", "frag0 T/A", "frag1 ", "frag0 T/B", "frag1 "}));
  EXPECT_EQ(drain(keep_first), (std::vector<std::string>{"short T/A", "frag0 T/A"}));
  EXPECT_EQ(drain(drop), (std::vector<std::string>{"short T/AB", "short T/", "short T/B", "frag0 T/A", "frag1 ",
                                                   "frag0 T/B", "frag1 ", "garbage", "garbage"}));
  EXPECT_EQ(drain(all).size(), 10u);  // no filter: everything
  spec.mode = LcmFilterSpec::Mode::kKeepChannels;
  spec.channels = {};
  ASSERT_TRUE(attach_lcm_filter(keep, spec).ok());  // no channel: nothing at all
  publish_mix(port);
  EXPECT_TRUE(drain(keep).empty());
  spec.channels = {std::string(64, 'x')};
  EXPECT_FALSE(attach_lcm_filter(keep, spec).ok());
  for (int fd : {keep, keep_first, drop, all}) close(fd);
}

// The kernel's count of datagrams dropped at the socket with this inode (/proc/net/udp, last
// column; a socket filter's rejections are counted there).
int64_t kernel_drops(ino_t inode) {
  std::ifstream f("/proc/net/udp");
  std::string line;
  std::getline(f, line);
  while (std::getline(f, line)) {
    std::istringstream in(line);
    std::vector<std::string> cols;
    for (std::string c; in >> c;) cols.push_back(c);
    if (cols.size() >= 13 && cols[9] == std::to_string(inode)) return std::stoll(cols.back());
  }
  return -1;
}

struct Inbox {
  std::mutex m;
  std::condition_variable cv;
  std::vector<std::pair<std::string, std::vector<uint8_t>>> got;
  std::vector<int64_t> stamps;
  Handler handler() {
    return [this](const ReceivedMessage& msg) {
      std::lock_guard<std::mutex> lock(m);
      got.emplace_back(std::string(msg.channel), std::vector<uint8_t>(msg.data, msg.data + msg.size));
      stamps.push_back(msg.receive_time_ns);
      cv.notify_all();
    };
  }
  size_t wait_count(size_t n, std::chrono::milliseconds t) {
    std::unique_lock<std::mutex> lock(m);
    cv.wait_for(lock, t, [&] { return got.size() >= n; });
    return got.size();
  }
};

TEST(LcmBusChannelFilter, AClientSocketDropsInTheKernelWhatItDoesNotSubscribe) {
  const int port = 7931;
  auto on_port = [&] {
    std::vector<UdpSocket> out;
    for (const UdpSocket& u : this_process_udp_sockets())
      if (u.port == port) out.push_back(u);
    return out;
  };
  const auto before = on_port();
  auto opened = LcmBus::open(lcm_url_for_port(port));
  ASSERT_TRUE(opened) << opened.error().message;
  LcmBus& bus = **opened;
  ASSERT_EQ(on_port().size(), before.size() + 1);
  ino_t inode = 0;  // the bus's socket: the one that is new
  for (const UdpSocket& u : udp_sockets_opened_since(before))
    if (u.port == port) inode = u.inode;
  Inbox box;
  ASSERT_GT(bus.subscribe("T/A", box.handler()), 0);
  ASSERT_EQ(bus.start().message(), "");
  const int64_t drops0 = kernel_drops(inode);
  ASSERT_GE(drops0, 0);
  lcm_t* lcm = lcm_create(lcm_url_for_port(port).c_str());
  const std::vector<uint8_t> small(40, 1);
  for (int i = 0; i < 100; ++i) lcm_publish(lcm, "T/FLOOD", small.data(), small.size());
  lcm_publish(lcm, "T/A", small.data(), small.size());
  EXPECT_EQ(box.wait_count(1, 2s), 1u);
  EXPECT_EQ(kernel_drops(inode) - drops0, 100);  // the 100 T/FLOOD datagrams never queued
  // A pattern subscription lets everything through again.
  Inbox all;
  const int pattern = bus.subscribe_pattern("T/.*", all.handler());
  ASSERT_GT(pattern, 0);
  for (int i = 0; i < 5; ++i) lcm_publish(lcm, "T/FLOOD", small.data(), small.size());
  EXPECT_EQ(all.wait_count(5, 2s), 5u);
  EXPECT_EQ(kernel_drops(inode) - drops0, 100);
  bus.unsubscribe(pattern);
  for (int i = 0; i < 5; ++i) lcm_publish(lcm, "T/FLOOD", small.data(), small.size());
  lcm_publish(lcm, "T/A", small.data(), small.size());
  EXPECT_EQ(box.wait_count(2, 2s), 2u);
  EXPECT_EQ(kernel_drops(inode) - drops0, 105);
  lcm_destroy(lcm);
  bus.stop();
}

struct Drops {
  std::mutex m;
  std::map<std::string, int64_t> by_reason;
  std::function<void(const std::string&, int64_t)> fn() {
    return [this](const std::string& r, int64_t n) {
      std::lock_guard<std::mutex> lock(m);
      by_reason[r] += n;
    };
  }
  int64_t get(const std::string& r) {
    std::lock_guard<std::mutex> lock(m);
    return by_reason.count(r) ? by_reason[r] : 0;
  }
};

TEST(LcmControlReader, DeliversLcmsShortMessagesOnItsChannelsAndCountsFragmentsAsTooLarge) {
  const int port = 7932;
  Drops drops;
  LcmControlReaderOptions o;
  o.group_address = kGroup;
  o.port = port;
  o.channels = {"T/A", "T/C"};
  o.on_drop = drops.fn();
  auto opened = LcmControlReader::open(o);
  ASSERT_TRUE(opened) << opened.error().message;
  LcmControlReader& reader = **opened;
  Inbox box;
  ASSERT_GT(reader.subscribe("T/A", box.handler()), 0);
  ASSERT_EQ(reader.subscribe("T/B", box.handler()), -1);  // not one of its channels
  reader.start();
  const int64_t t0 = monotonic_ns();
  publish_mix(port);
  lcm_t* lcm = lcm_create(lcm_url_for_port(port).c_str());
  std::vector<uint8_t> payload;
  for (int i = 0; i < 20; ++i) {
    payload = {static_cast<uint8_t>(i), 0, 255, static_cast<uint8_t>(i * 7)};
    lcm_publish(lcm, "T/A", payload.data(), payload.size());
  }
  lcm_destroy(lcm);
  ASSERT_EQ(box.wait_count(21, 3s), 21u);
  std::this_thread::sleep_for(200ms);
  reader.stop();
  std::lock_guard<std::mutex> lock(box.m);
  ASSERT_EQ(box.got.size(), 21u);  // publish_mix's short T/A, then the 20 in order
  EXPECT_EQ(box.got[0].second, std::vector<uint8_t>(40, 1));
  for (int i = 0; i < 20; ++i) {
    EXPECT_EQ(box.got[static_cast<size_t>(i + 1)].first, "T/A");
    EXPECT_EQ(box.got[static_cast<size_t>(i + 1)].second,
              (std::vector<uint8_t>{static_cast<uint8_t>(i), 0, 255, static_cast<uint8_t>(i * 7)}));
  }
  for (int64_t s : box.stamps) {
    EXPECT_GE(s, t0 - 1'000'000);  // the kernel's receive stamp, on the monotonic clock
    EXPECT_LE(s, monotonic_ns());
  }
  EXPECT_EQ(drops.get("too_large.A"), 1);  // the 100 kB T/A message, refused at fragment 0
  EXPECT_EQ(drops.get("malformed.lcm_header"), 0);  // garbage never reached the socket
  EXPECT_GE(reader.batches_read(), 1);
}

// The flood is queued before the reader starts, so it finds full batches (it is behind) and
// the buckets apply: 640 datagrams from one sender, 5 from another among them.
TEST(LcmControlReader, RateLimitsEachSenderWhileBehindSoAnotherSenderGetsThrough) {
  const int port = 7933;
  Drops drops;
  LcmControlReaderOptions o;
  o.group_address = kGroup;
  o.port = port;
  o.recv_buf_bytes = 2 * 1024 * 1024;  // holds the 645 datagrams
  o.channels = {"T/IN"};
  o.source_rate_hz = 50;
  o.source_burst = 10;
  o.block_s = 0;  // the bucket alone (the kernel block: the next test)
  o.on_drop = drops.fn();
  auto opened = LcmControlReader::open(o);
  ASSERT_TRUE(opened) << opened.error().message;
  LcmControlReader& reader = **opened;
  std::mutex m;
  std::map<uint8_t, int> per_sender;
  std::condition_variable cv;
  reader.subscribe("T/IN", [&](const ReceivedMessage& msg) {
    std::lock_guard<std::mutex> lock(m);
    ++per_sender[msg.data[0]];
    cv.notify_all();
  });
  lcm_t* flooder = lcm_create(lcm_url_for_port(port).c_str());
  lcm_t* polite = lcm_create(lcm_url_for_port(port).c_str());
  const uint8_t f = 1, p = 2;
  for (int i = 0; i < 640; ++i) {
    lcm_publish(flooder, "T/IN", &f, 1);
    if (i % 128 == 0) lcm_publish(polite, "T/IN", &p, 1);
  }
  const int64_t t0 = monotonic_ns();
  reader.start();
  {
    std::unique_lock<std::mutex> lock(m);
    cv.wait_for(lock, 2s, [&] { return per_sender[p] >= 5; });
  }
  const double elapsed_s = static_cast<double>(monotonic_ns() - t0) * 1e-9;
  std::this_thread::sleep_for(200ms);
  reader.stop();
  lcm_destroy(flooder);
  lcm_destroy(polite);
  std::lock_guard<std::mutex> lock(m);
  EXPECT_EQ(per_sender[p], 5);  // all of the polite sender's, whatever the flooder sent
  // The flooder: its burst of 10 plus 50/s while the reader was behind, plus at most the one
  // batch that was not full (< 64 datagrams, read when nothing else waited).
  EXPECT_GE(per_sender[f], 10);
  EXPECT_LE(per_sender[f], 10 + 63 + static_cast<int>(50 * elapsed_s) + 1);
  EXPECT_EQ(per_sender[f] + drops.get("source_rate_limited.IN"), 640);  // each one delivered or counted
  EXPECT_EQ(reader.datagrams_read(), 645);
}

// A sender found over its bucket while the reader is behind is then dropped in the kernel
// (its datagrams never queue, the socket's drop count rises by each of them) for block_s, while
// another sender's datagrams still arrive; after block_s it is received again.
TEST(LcmControlReader, BlocksASenderOverItsBucketInTheKernelForAWhile) {
  const int port = 7935;
  Drops drops;
  LcmControlReaderOptions o;
  o.group_address = kGroup;
  o.port = port;
  o.recv_buf_bytes = 2 * 1024 * 1024;
  o.channels = {"T/IN"};
  o.source_rate_hz = 50;
  o.source_burst = 10;
  o.block_s = 0.5;
  o.on_drop = drops.fn();
  auto opened = LcmControlReader::open(o);
  ASSERT_TRUE(opened) << opened.error().message;
  LcmControlReader& reader = **opened;
  struct stat st {};
  ASSERT_EQ(fstat(reader.fd(), &st), 0);
  std::mutex m;
  std::map<uint8_t, int> per_sender;
  reader.subscribe("T/IN", [&](const ReceivedMessage& msg) {
    std::lock_guard<std::mutex> lock(m);
    ++per_sender[msg.data[0]];
  });
  auto count = [&](uint8_t who) {
    std::lock_guard<std::mutex> lock(m);
    return per_sender[who];
  };
  lcm_t* flooder = lcm_create(lcm_url_for_port(port).c_str());
  lcm_t* polite = lcm_create(lcm_url_for_port(port).c_str());
  const uint8_t f = 1, p = 2;
  for (int i = 0; i < 640; ++i) lcm_publish(flooder, "T/IN", &f, 1);
  reader.start();
  for (int i = 0; i < 100 && reader.datagrams_read() < 640; ++i) std::this_thread::sleep_for(10ms);
  ASSERT_EQ(reader.datagrams_read(), 640);
  EXPECT_EQ(reader.sources_blocked(), 1);
  const int64_t drops0 = kernel_drops(st.st_ino);
  const int f0 = count(f);
  const int64_t t_block = monotonic_ns();
  for (int i = 0; i < 100; ++i) lcm_publish(flooder, "T/IN", &f, 1);
  for (int i = 0; i < 3; ++i) lcm_publish(polite, "T/IN", &p, 1);
  std::this_thread::sleep_for(100ms);
  if (monotonic_ns() - t_block < 400'000'000) {  // still inside the block (a loaded host may stall us)
    EXPECT_EQ(kernel_drops(st.st_ino) - drops0, 100);
    EXPECT_EQ(count(f), f0);
  }
  EXPECT_EQ(count(p), 3);
  std::this_thread::sleep_for(600ms);  // the block has run out
  for (int i = 0; i < 5; ++i) lcm_publish(flooder, "T/IN", &f, 1);
  for (int i = 0; i < 100 && count(f) < f0 + 5; ++i) std::this_thread::sleep_for(10ms);
  EXPECT_EQ(count(f), f0 + 5);
  reader.stop();
  lcm_destroy(flooder);
  lcm_destroy(polite);
}

TEST(LcmBusBatched, RoutesItsBatchedChannelsToTheReaderAndTheRestToLcm) {
  const int port = 7934;
  Drops drops;
  LcmBusOptions o;
  o.batched_channels = {"T/IN"};
  o.on_drop = drops.fn();
  auto opened = LcmBus::open(lcm_url_for_port(port), o);
  ASSERT_TRUE(opened) << opened.error().message;
  LcmBus& bus = **opened;
  Inbox in, other;
  const int in_sub = bus.subscribe("T/IN", in.handler());
  ASSERT_GT(in_sub, 0);
  ASSERT_GT(bus.subscribe("T/OTHER", other.handler()), 0);
  ASSERT_EQ(bus.start().message(), "");
  lcm_t* lcm = lcm_create(lcm_url_for_port(port).c_str());
  const std::vector<uint8_t> a = {1, 2, 3}, big(70000, 9);
  lcm_publish(lcm, "T/IN", a.data(), a.size());
  lcm_publish(lcm, "T/OTHER", a.data(), a.size());
  lcm_publish(lcm, "T/OTHER", big.data(), big.size());  // fragments, through LCM's own receive
  lcm_publish(lcm, "T/IN", big.data(), big.size());     // refused: too large for the reader
  EXPECT_EQ(in.wait_count(1, 2s), 1u);
  EXPECT_EQ(other.wait_count(2, 2s), 2u);
  std::this_thread::sleep_for(200ms);
  {
    std::lock_guard<std::mutex> lock(in.m);
    EXPECT_EQ(in.got.size(), 1u);  // once: LCM's own socket does not also deliver it
    EXPECT_EQ(in.got[0].second, a);
  }
  {
    std::lock_guard<std::mutex> lock(other.m);
    EXPECT_EQ(other.got[1].second, big);
  }
  EXPECT_EQ(drops.get("too_large.IN"), 1);
  bus.unsubscribe(in_sub);
  lcm_publish(lcm, "T/IN", a.data(), a.size());
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(in.wait_count(2, 0ms), 1u);
  lcm_destroy(lcm);
  bus.stop();
}

}  // namespace
}  // namespace tunesim::transport
