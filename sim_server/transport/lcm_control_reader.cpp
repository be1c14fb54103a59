#include "sim_server/transport/lcm_control_reader.hpp"

#include "sim_server/transport/lcm_channel_filter.hpp"
#include "sim_server/transport/lcm_datagram.hpp"
#include "sim_server/transport/lcm_source_filter.hpp"

#include <arpa/inet.h>
#include <errno.h>
#include <netinet/in.h>
#include <poll.h>
#include <pthread.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <iterator>
#include <cstring>

namespace tunesim::transport {

namespace {
constexpr unsigned kBatch = 64;
constexpr size_t kSlotBytes = 65536;  // the largest UDP payload: no short message is cut
constexpr int64_t kSuspectNs = 10'000'000'000;  // after a block, the bucket applies even when not behind

int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}
}  // namespace

std::string channel_reason_suffix(const std::string& channel) {
  const size_t slash = channel.rfind('/');
  return slash == std::string::npos ? channel : channel.substr(slash + 1);
}

Result<std::unique_ptr<LcmControlReader>> LcmControlReader::open(LcmControlReaderOptions options) {
  std::unique_ptr<LcmControlReader> reader(new LcmControlReader(std::move(options)));
  if (auto opened = reader->open_socket(); !opened) return error("lcm control reader: " + opened.error().message);
  return reader;  // the destructor closes a socket left half set up
}

Result<void> LcmControlReader::open_socket() {
  auto sys_error = [](const std::string& what) { return error(what + ": " + std::strerror(errno)); };
  if (options_.channels.empty() || options_.source_rate_hz <= 0 || options_.source_burst < 1 || options_.max_sources < 1)
    return error("invalid options (no channel, or a rate, burst or source count below its minimum)");
  fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) return sys_error("socket");
  // The filter first, so nothing else is ever queued on this socket.
  if (options_.local_sources_only) local_addresses_ = local_ipv4_addresses();
  if (auto attached = attach_lcm_filter(fd_, filter_spec()); !attached) return attached;
  const int one = 1;
  if (setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) != 0) return sys_error("SO_REUSEADDR");
  if (setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMPNS, &one, sizeof one) != 0) return sys_error("SO_TIMESTAMPNS");
  if (options_.recv_buf_bytes > 0)  // best effort, as LCM (capped at net.core.rmem_max)
    setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &options_.recv_buf_bytes, sizeof options_.recv_buf_bytes);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_ANY);  // as LCM: the group is received on the port
  addr.sin_port = htons(static_cast<uint16_t>(options_.port));
  if (bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0)
    return sys_error("bind to port " + std::to_string(options_.port));
  ip_mreq mreq{};
  mreq.imr_multiaddr.s_addr = htonl(options_.group_address);
  mreq.imr_interface.s_addr = htonl(INADDR_ANY);
  if (setsockopt(fd_, IPPROTO_IP, IP_ADD_MEMBERSHIP, &mreq, sizeof mreq) != 0) return sys_error("IP_ADD_MEMBERSHIP");
  return {};
}

LcmFilterSpec LcmControlReader::filter_spec() const {
  LcmFilterSpec spec;
  spec.local_sources_only = options_.local_sources_only;
  spec.local_addresses = local_addresses_;
  spec.mode = LcmFilterSpec::Mode::kKeepChannels;
  spec.channels = options_.channels;
  spec.keep_all_fragments = false;
  for (const auto& [source, until] : blocked_)
    spec.blocked_sources.emplace_back(static_cast<uint32_t>(source >> 16), static_cast<uint16_t>(source & 0xffff));
  return spec;
}

LcmControlReader::~LcmControlReader() {
  stop();
  if (fd_ >= 0) close(fd_);
}

bool LcmControlReader::handles(const std::string& channel) const {
  return std::find(options_.channels.begin(), options_.channels.end(), channel) != options_.channels.end();
}

int LcmControlReader::subscribe(const std::string& channel, Handler handler) {
  if (fd_ < 0 || !handles(channel)) return -1;
  std::lock_guard<std::mutex> lock(mutex_);
  auto next = std::make_shared<std::vector<Sub>>(*subs_);
  const int id = next_id_++;
  next->push_back(Sub{id, channel, std::move(handler)});
  subs_ = std::move(next);
  return id;
}

void LcmControlReader::unsubscribe(int id) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto next = std::make_shared<std::vector<Sub>>(*subs_);
  next->erase(std::remove_if(next->begin(), next->end(), [&](const Sub& s) { return s.id == id; }), next->end());
  subs_ = std::move(next);
}

void LcmControlReader::start() {
  if (fd_ < 0 || thread_.joinable()) return;
  stop_ = false;
  thread_ = std::thread([this] { run(); });
}

void LcmControlReader::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

bool LcmControlReader::suspect(uint64_t source, int64_t now_ns) const {
  const auto it = buckets_.find(source);
  return it != buckets_.end() && it->second.suspect_until_ns > now_ns;
}

bool LcmControlReader::admit(uint64_t source, int64_t now_ns) {
  auto it = buckets_.find(source);
  if (it == buckets_.end()) {
    if (buckets_.size() >= options_.max_sources) {
      auto oldest = std::min_element(buckets_.begin(), buckets_.end(),
                                     [](const auto& a, const auto& b) { return a.second.last_ns < b.second.last_ns; });
      buckets_.erase(oldest);
    }
    it = buckets_.emplace(source, Bucket{options_.source_burst, now_ns, 0}).first;
  }
  Bucket& b = it->second;  // refilled only when consulted: the same tokens as a continuous refill
  // last_ns may lie ahead: a blocked sender's bucket refills only from the end of its block.
  const double dt_s = static_cast<double>(std::max<int64_t>(0, now_ns - b.last_ns)) * 1e-9;
  b.tokens = std::min(options_.source_burst, b.tokens + dt_s * options_.source_rate_hz);
  b.last_ns = std::max(b.last_ns, now_ns);
  if (b.tokens < 1) return false;
  b.tokens -= 1;
  return true;
}

void LcmControlReader::run() {
  pthread_setname_np(pthread_self(), "lcm-control");  // for per-thread CPU figures (top -H, benches)
  std::vector<uint8_t> buffers(kBatch * kSlotBytes);
  std::vector<mmsghdr> msgs(kBatch);
  std::vector<iovec> iovs(kBatch);
  std::vector<sockaddr_in> sources(kBatch);
  constexpr size_t kControlBytes = CMSG_SPACE(sizeof(timespec));
  std::vector<uint8_t> controls(kBatch * kControlBytes);
  // Drops counted per batch and reported once per batch: per channel, rate-limited and too large.
  const size_t nch = options_.channels.size();
  std::vector<int64_t> rate_limited(nch, 0), too_large(nch, 0);
  int64_t malformed = 0;
  std::vector<std::string> rate_limited_reason, too_large_reason;
  for (const auto& c : options_.channels) {
    rate_limited_reason.push_back("source_rate_limited." + channel_reason_suffix(c));
    too_large_reason.push_back("too_large." + channel_reason_suffix(c));
  }
  while (!stop_.load(std::memory_order_relaxed)) {
    if (!blocked_.empty()) {  // blocks that have run out (also while nothing else arrives)
      const int64_t now = monotonic_ns();
      const size_t before = blocked_.size();
      for (auto it = blocked_.begin(); it != blocked_.end();) it = it->second <= now ? blocked_.erase(it) : std::next(it);
      if (blocked_.size() != before) (void)attach_lcm_filter(fd_, filter_spec());  // as below
    }
    pollfd p{fd_, POLLIN, 0};
    if (poll(&p, 1, blocked_.empty() ? 50 : 10) <= 0) continue;
    for (unsigned i = 0; i < kBatch; ++i) {
      iovs[i] = iovec{buffers.data() + i * kSlotBytes, kSlotBytes};
      msgs[i] = mmsghdr{};
      msgs[i].msg_hdr.msg_iov = &iovs[i];
      msgs[i].msg_hdr.msg_iovlen = 1;
      msgs[i].msg_hdr.msg_name = &sources[i];
      msgs[i].msg_hdr.msg_namelen = sizeof(sockaddr_in);
      msgs[i].msg_hdr.msg_control = controls.data() + i * kControlBytes;
      msgs[i].msg_hdr.msg_controllen = kControlBytes;
    }
    const int n = recvmmsg(fd_, msgs.data(), kBatch, MSG_DONTWAIT, nullptr);
    if (n <= 0) continue;
    datagrams_read_.fetch_add(n, std::memory_order_relaxed);
    batches_read_.fetch_add(1, std::memory_order_relaxed);
    const int64_t now_mono = monotonic_ns(), now_real = realtime_ns();
    // A full batch: more datagrams wait, the reader is behind and senders compete for it.
    const bool behind = static_cast<unsigned>(n) == kBatch;
    bool filter_changed = false;
    const std::shared_ptr<const std::vector<Sub>> subs = [&] {
      std::lock_guard<std::mutex> lock(mutex_);
      return subs_;
    }();
    for (int i = 0; i < n; ++i) {
      const mmsghdr& m = msgs[static_cast<size_t>(i)];
      const uint8_t* data = buffers.data() + static_cast<size_t>(i) * kSlotBytes;
      const LcmDatagram d = parse_lcm_datagram(data, m.msg_len);
      size_t ch = nch;
      if (d.kind != LcmDatagram::Kind::kNotLcm && !(m.msg_hdr.msg_flags & MSG_TRUNC))
        for (ch = 0; ch < nch && options_.channels[ch] != d.channel; ++ch) {
        }
      if (ch == nch) {  // the socket filter lets none through; counted should it ever happen
        ++malformed;
        continue;
      }
      if (d.kind == LcmDatagram::Kind::kFragment) {  // the filter keeps only fragment 0 of ours
        ++too_large[ch];
        continue;
      }
      const sockaddr_in& src = sources[static_cast<size_t>(i)];
      const uint64_t source = (uint64_t{ntohl(src.sin_addr.s_addr)} << 16) | ntohs(src.sin_port);
      if ((behind || suspect(source, now_mono)) && !admit(source, now_mono)) {
        ++rate_limited[ch];
        const int64_t unblock_ns = now_mono + static_cast<int64_t>(options_.block_s * 1e9);
        if (options_.block_s > 0 && blocked_.size() < kMaxBlockedSources && blocked_.emplace(source, unblock_ns).second) {
          Bucket& b = buckets_[source];  // after the block: no burst, the rate only
          b.tokens = 0;
          b.last_ns = unblock_ns;
          b.suspect_until_ns = unblock_ns + kSuspectNs;
          filter_changed = true;
          sources_blocked_.fetch_add(1, std::memory_order_relaxed);
        }
        continue;
      }
      int64_t received_ns = now_mono;  // the kernel's stamp moved onto CLOCK_MONOTONIC
      for (cmsghdr* c = CMSG_FIRSTHDR(&m.msg_hdr); c; c = CMSG_NXTHDR(const_cast<msghdr*>(&m.msg_hdr), c)) {
        if (c->cmsg_level != SOL_SOCKET || c->cmsg_type != SCM_TIMESTAMPNS) continue;
        timespec ts{};
        std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
        const int64_t age_ns = now_real - (static_cast<int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec);
        if (age_ns > 0) received_ns = now_mono - std::min<int64_t>(age_ns, 60'000'000'000LL);
      }
      ReceivedMessage msg;
      msg.channel = options_.channels[ch];
      msg.data = d.payload;
      msg.size = d.payload_size;
      msg.receive_time_ns = received_ns;
      for (const Sub& s : *subs)
        if (s.channel == msg.channel) s.handler(msg);
    }
    if (filter_changed) (void)attach_lcm_filter(fd_, filter_spec());  // cannot fail: the same program with <= 64 senders more
    if (!options_.on_drop) continue;
    for (size_t c = 0; c < nch; ++c) {
      if (rate_limited[c] > 0) options_.on_drop(rate_limited_reason[c], rate_limited[c]);
      if (too_large[c] > 0) options_.on_drop(too_large_reason[c], too_large[c]);
      rate_limited[c] = too_large[c] = 0;
    }
    if (malformed > 0) options_.on_drop("malformed.lcm_header", malformed);
    malformed = 0;
  }
}

}  // namespace tunesim::transport
