#pragma once
// A batched receive path for a few small LCM channels (the daemon's INPUT, REQUEST and
// FRAME_REQUEST), beside LCM's own: its own UDP socket joined to the LCM group (SO_REUSEADDR, as
// LCM's socket, so both receive the group), a socket filter that keeps only short messages on
// those channels (and fragment 0 of a message on them, to count it), recvmmsg in batches of 64,
// and a per-source (address, port) token bucket before the handler, i.e. before decode and HMAC.
// The bucket is consulted only while the reader is behind (a batch came back full, so more
// datagrams wait): then each sender gets its rate and the rest of a flooder's datagrams cost a
// map lookup; while the reader keeps up nothing is dropped here (the daemon's per-client limits
// after authentication still apply).
// A sender found over its bucket while the reader is behind is also blocked in the kernel for
// block_s: the socket filter is re-attached with its (address, port), so its datagrams no
// longer queue in front of everyone else's (the kernel drops at a full socket whatever the
// sender, so a reader that falls behind would otherwise lose a well-behaved sender's share
// too). At most kMaxBlockedSources at once; its own later datagrams show as seq gaps. After a
// block the sender's bucket starts empty (its rate, no burst) and for 10 s applies even while
// the reader keeps up, so a flooder let through again is blocked again at once instead of first
// filling the socket; a sender back within its rate is not.
//
// Why: LCM 1.3 reads one datagram per select + recvmsg in its read thread, then a pipe
// notification, a regex match and another select in lcm_handle per message; same-host flooders
// outrun that, the kernel drops at the full socket whatever the sender, and a well-behaved
// client's inputs go with the flood. Reading in batches costs one syscall per 64 datagrams, and
// a flooder over its bucket costs a map lookup, not a decode and an HMAC.
//
// Wire protocol: LCM's (lcm_datagram.hpp); a message on these channels that LCM sent as
// fragments (LC03: more than ~64 KB) is refused and counted as "too_large.<CH>". Drops are
// reported through on_drop as "source_rate_limited.<CH>", "too_large.<CH>", "malformed.lcm_header"
// where <CH> is the last component of the channel name (TUNESIM/sim/INPUT -> INPUT).
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "sim_server/transport/bus.hpp"
#include "sim_server/transport/lcm_channel_filter.hpp"

namespace tunesim::transport {

struct LcmControlReaderOptions {
  uint32_t group_address = 0;  // IPv4 multicast group, host byte order
  int port = 7667;
  int recv_buf_bytes = 256 * 1024;  // SO_RCVBUF (the kernel doubles it): bounds a datagram's wait
  bool local_sources_only = true;
  std::vector<std::string> channels;  // exact names; datagrams on others never reach the socket
  double source_rate_hz = 4000;       // per (address, port); > 0
  double source_burst = 200;          // >= 1
  size_t max_sources = 1024;          // tracked buckets; the least recently seen is evicted
  double block_s = 1.0;               // kernel block of a sender over its bucket; 0: none
  std::function<void(const std::string& reason, int64_t n)> on_drop;  // any thread; may be empty
};

class LcmControlReader {
 public:
  // The reader with its socket bound, joined and filtered (not started), or why not.
  static Result<std::unique_ptr<LcmControlReader>> open(LcmControlReaderOptions options);
  ~LcmControlReader();
  LcmControlReader(const LcmControlReader&) = delete;
  LcmControlReader& operator=(const LcmControlReader&) = delete;

  bool handles(const std::string& channel) const;
  // Thread-safe; handlers run on the reader's thread in arrival order. channel must be one of
  // the options' channels. Returns an id > 0, or -1.
  int subscribe(const std::string& channel, Handler handler);
  void unsubscribe(int id);
  void start();
  void stop();  // joins within ~50 ms; no handler runs afterwards
  int fd() const { return fd_; }

  // Counters for benches and tests (relaxed, any thread).
  int64_t datagrams_read() const { return datagrams_read_.load(std::memory_order_relaxed); }
  int64_t batches_read() const { return batches_read_.load(std::memory_order_relaxed); }
  int64_t sources_blocked() const { return sources_blocked_.load(std::memory_order_relaxed); }

 private:
  struct Bucket {
    double tokens = 0;
    int64_t last_ns = 0;
    int64_t suspect_until_ns = 0;  // after a block: the bucket applies even when not behind
  };
  struct Sub {
    int id;
    std::string channel;
    Handler handler;
  };
  explicit LcmControlReader(LcmControlReaderOptions options) : options_(std::move(options)) {}
  Result<void> open_socket();
  LcmFilterSpec filter_spec() const;  // channels, sources, and the senders in blocked_
  void attach_filter();       // the channel filter with the blocked senders of blocked_
  void run();
  bool admit(uint64_t source, int64_t now_ns);
  bool suspect(uint64_t source, int64_t now_ns) const;

  LcmControlReaderOptions options_;
  int fd_ = -1;
  std::mutex mutex_;
  std::shared_ptr<const std::vector<Sub>> subs_ = std::make_shared<std::vector<Sub>>();
  int next_id_ = 1;
  std::map<uint64_t, Bucket> buckets_;  // reader thread only
  std::map<uint64_t, int64_t> blocked_;  // sender -> unblock time (ns), reader thread only
  std::vector<uint32_t> local_addresses_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::atomic<int64_t> datagrams_read_{0}, batches_read_{0}, sources_blocked_{0};
};

// "TUNESIM/sim/INPUT" -> "INPUT" (the reason suffix the daemon's counters use).
std::string channel_reason_suffix(const std::string& channel);

}  // namespace tunesim::transport
