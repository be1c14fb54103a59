#include "sim_server/transport/lcm_bus.hpp"

#include "sim_server/transport/lcm_channel_filter.hpp"
#include "sim_server/transport/lcm_control_reader.hpp"
#include "sim_server/transport/lcm_source_filter.hpp"
#include "sim_server/transport/udp_sockets.hpp"

#include <lcm/lcm.h>
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <fstream>
#include <regex>

namespace tunesim::transport {

int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

namespace {
int recv_buf_bytes() {
  long rmem_max = 0;
  std::ifstream f("/proc/sys/net/core/rmem_max");
  if (f >> rmem_max && rmem_max > 0 && rmem_max < kDefaultLcmRecvBufBytes) return static_cast<int>(rmem_max);
  return kDefaultLcmRecvBufBytes;
}
// LCM subscriptions are regexes; an exact channel name must have its metacharacters escaped.
std::string regex_escape(const std::string& s) {
  static const std::string meta = R"(\^$.|?*+()[]{})";
  std::string out;
  for (char c : s) {
    if (meta.find(c) != std::string::npos) out.push_back('\\');
    out.push_back(c);
  }
  return out;
}
}  // namespace

std::string lcm_url_for_port(int port) {
  return "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0&recv_buf_size=" + std::to_string(recv_buf_bytes());
}
std::string default_lcm_url() { return lcm_url_for_port(7667); }

struct LcmBus::Subscription {
  Handler handler;
  lcm_subscription_t* lcm_sub = nullptr;
  std::string exact_channel;  // empty: a pattern subscription
  int reader_id = -1;         // > 0: on the batched reader
  std::atomic<bool> active{true};
};

namespace {
int64_t realtime_us() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000LL + ts.tv_nsec / 1000;
}
// LCM stamps each datagram with the wall time it reached the socket (SO_TIMESTAMP); its age
// moved onto CLOCK_MONOTONIC includes the wait in LCM's queue. Clamped to [now - 60 s, now].
int64_t receive_monotonic_ns(int64_t recv_utime) {
  const int64_t now = monotonic_ns();
  const int64_t age_us = realtime_us() - recv_utime;
  if (recv_utime <= 0 || age_us <= 0) return now;
  return now - std::min<int64_t>(age_us, 60'000'000) * 1000;
}

void on_lcm_message(const lcm_recv_buf_t* rbuf, const char* channel, void* user) {
  auto* sub = static_cast<LcmBus::Subscription*>(user);
  if (!sub->active.load(std::memory_order_acquire)) return;
  ReceivedMessage m;
  m.channel = channel;
  m.data = static_cast<const uint8_t*>(rbuf->data);
  m.size = rbuf->data_size;
  m.receive_time_ns = receive_monotonic_ns(rbuf->recv_utime);
  sub->handler(m);
}
}  // namespace

namespace {
// Receive threads run as SCHED_BATCH, which the scheduler never lets preempt the running thread
// when it wakes: over multicast loopback every datagram reaches every socket on the group, so the
// daemon's sim thread wakes its own receive thread with each STATE it sends, and a normal thread
// woken that way takes the CPU from the sim thread mid-tick. They still get their fair share of
// the CPU. Best effort: switching between SCHED_OTHER and SCHED_BATCH needs no privilege.
void make_this_thread_batch() {
  sched_param sp{};
  sched_setscheduler(0, SCHED_BATCH, &sp);
}

// Opens LCM's receive socket and starts its receive thread, which inherits the caller's policy:
// SCHED_BATCH for its creation, then the caller's own policy back.
int open_receive_socket_as_batch(lcm_t* lcm) {
  const int policy = sched_getscheduler(0);
  sched_param saved{};
  sched_getparam(0, &saved);
  if (policy == SCHED_OTHER) make_this_thread_batch();
  const int fd = lcm_get_fileno(lcm);
  if (policy == SCHED_OTHER) sched_setscheduler(0, policy, &saved);
  return fd;
}
}  // namespace

namespace {
// LCM does not expose its receive socket (lcm_get_fileno gives the notification pipe of its
// read thread), so the socket is found as the one AF_INET UDP socket bound to the URL's port
// that appeared while LCM opened it. Bus constructions in this process are serialised so two
// buses on one port cannot take each other's socket.
std::mutex& socket_discovery_mutex() {
  static std::mutex m;
  return m;
}
}  // namespace

LcmBus::LcmBus(std::string url, LcmBusOptions options) : url_(std::move(url)), options_(std::move(options)) {}

Result<std::unique_ptr<LcmBus>> LcmBus::open(const std::string& url, LcmBusOptions options) {
  std::unique_ptr<LcmBus> bus(new LcmBus(url.empty() ? default_lcm_url() : url, std::move(options)));
  if (auto opened = bus->init(); !opened) return opened.error();
  return bus;
}

Result<void> LcmBus::init() {
  std::lock_guard<std::mutex> discovery(socket_discovery_mutex());
  lcm_ = lcm_create(url_.c_str());
  if (lcm_ == nullptr) return Error{"lcm: cannot create LCM instance for URL '" + url_ + "'", "lcm-url", url_, "an LCM URL"};
  const int port = udpm_url_port(url_);
  const std::vector<UdpSocket> before = port >= 0 ? this_process_udp_sockets() : std::vector<UdpSocket>{};
  // The udpm provider opens its receive socket on first use: make it exist now (its thread a
  // batch thread), then filter it.
  const bool opened = open_receive_socket_as_batch(lcm_) >= 0;
  if (port < 0) return {};
  int found = 0;
  for (const UdpSocket& u : udp_sockets_opened_since(before)) {
    if (u.port != port) continue;
    recv_fd_ = u.fd;
    ++found;
  }
  if (found != 1) recv_fd_ = -1;
  if (!options_.allow_remote) local_addresses_ = local_ipv4_addresses();
  std::string err = !opened ? "lcm: cannot open the receive socket" : "";
  if (err.empty() && recv_fd_ >= 0) {
    std::lock_guard<std::mutex> lock(filter_mutex_);
    refresh_channel_filter();
  } else if (err.empty() && !options_.allow_remote) {
    err = restrict_lcm_to_local_sources(port).message();  // every socket on the port: no channel filter
  }
  if (err.empty() && !options_.batched_channels.empty() && udpm_url_group(url_) != 0) {
    LcmControlReaderOptions r;
    r.group_address = udpm_url_group(url_);
    r.port = port;
    r.local_sources_only = !options_.allow_remote;
    r.channels = options_.batched_channels;
    r.source_rate_hz = options_.batched_source_rate_hz;
    r.source_burst = options_.batched_source_burst;
    r.on_drop = options_.on_drop;
    auto reader = LcmControlReader::open(std::move(r));
    if (reader) reader_ = std::move(*reader);
    else err = reader.error().message;
  }
  if (err.empty()) return {};
  reader_.reset();
  lcm_destroy(lcm_);
  lcm_ = nullptr;
  if (options_.allow_remote) return error("lcm: " + err);
  return error("lcm: cannot restrict '" + url_ + "' to datagrams from this host (" + err +
               "); pass --allow-remote to accept other hosts");
}

void LcmBus::refresh_channel_filter() {
  if (recv_fd_ < 0) return;
  LcmFilterSpec spec;
  spec.local_sources_only = !options_.allow_remote;
  spec.local_addresses = local_addresses_;
  spec.mode = pattern_subscriptions_ > 0 ? LcmFilterSpec::Mode::kAcceptAll : LcmFilterSpec::Mode::kKeepChannels;
  for (const auto& [channel, count] : exact_channels_)
    if (count > 0) spec.channels.push_back(channel);
  if (attach_lcm_filter(recv_fd_, spec)) return;
  spec.mode = LcmFilterSpec::Mode::kAcceptAll;  // e.g. a channel name LCM itself would refuse
  (void)attach_lcm_filter(recv_fd_, spec);  // failing, LCM's queue still carries every message
}

LcmBus::~LcmBus() {
  stop();
  reader_.reset();
  if (lcm_) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& [id, sub] : subs_)
      if (sub->lcm_sub) lcm_unsubscribe(lcm_, sub->lcm_sub);
    lcm_destroy(lcm_);
  }
}

Result<void> lcm_publish_checked(lcm_t* lcm, std::string_view channel, const void* data, size_t size) {
  if (!lcm) return error("lcm: not connected");
  const std::string ch(channel);
  if (size > static_cast<size_t>(INT32_MAX)) return error("lcm: message too large");
  if (lcm_publish(lcm, ch.c_str(), data, static_cast<unsigned int>(size)) != 0)
    return error("lcm: publish on '" + ch + "' failed");
  return {};
}

Result<void> LcmBus::publish(std::string_view channel, const void* data, size_t size) {
  return lcm_publish_checked(lcm_, channel, data, size);
}

SubscriptionId LcmBus::subscribe(const std::string& channel, Handler handler) {
  if (!lcm_) return -1;
  if (reader_ && reader_->handles(channel)) {
    const int reader_id = reader_->subscribe(channel, std::move(handler));
    if (reader_id < 0) return -1;
    auto sub = std::make_unique<Subscription>();
    sub->reader_id = reader_id;
    sub->exact_channel = channel;
    std::lock_guard<std::mutex> lock(mutex_);
    const SubscriptionId id = next_id_++;
    subs_[id] = std::move(sub);
    return id;
  }
  return add_lcm_subscription(regex_escape(channel), std::move(handler), channel);
}

SubscriptionId LcmBus::subscribe_pattern(const std::string& pattern, Handler handler) {
  return add_lcm_subscription(pattern, std::move(handler), "");
}

SubscriptionId LcmBus::add_lcm_subscription(const std::string& pattern, Handler handler, const std::string& exact_channel) {
  if (!lcm_) return -1;
  try {
    std::regex check(pattern);
  } catch (const std::regex_error&) {
    return -1;
  }
  auto sub = std::make_unique<Subscription>();
  sub->handler = std::move(handler);
  sub->exact_channel = exact_channel;
  {  // the kernel filter lets the channel through before LCM dispatches it
    std::lock_guard<std::mutex> lock(filter_mutex_);
    if (exact_channel.empty())
      ++pattern_subscriptions_;
    else
      ++exact_channels_[exact_channel];
    refresh_channel_filter();
  }
  // Released to LCM's dispatch thread (which loads `active` first): LCM's own handler lock is a
  // glib futex that ThreadSanitizer cannot see, so this store is what orders the construction
  // before the first call for TSan as it does for the hardware.
  sub->active.store(true, std::memory_order_release);
  // Not under mutex_: LCM holds its own handler lock while dispatching, and a handler may subscribe.
  sub->lcm_sub = lcm_subscribe(lcm_, pattern.c_str(), &on_lcm_message, sub.get());
  if (!sub->lcm_sub) {
    std::lock_guard<std::mutex> lock(filter_mutex_);
    if (exact_channel.empty())
      --pattern_subscriptions_;
    else
      --exact_channels_[exact_channel];
    refresh_channel_filter();
    return -1;
  }
  // LCM's default per-subscription queue (30 messages) drops bursts, e.g. 1 kHz STATE + acks.
  lcm_subscription_set_queue_capacity(sub->lcm_sub, kLcmSubscriptionQueueCapacity);
  std::lock_guard<std::mutex> lock(mutex_);
  const SubscriptionId id = next_id_++;
  subs_[id] = std::move(sub);
  return id;
}

void LcmBus::unsubscribe(SubscriptionId id) {
  lcm_subscription_t* lcm_sub = nullptr;
  int reader_id = -1;
  std::string exact_channel;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = subs_.find(id);
    if (it == subs_.end() || !it->second->active) return;
    it->second->active = false;
    lcm_sub = it->second->lcm_sub;
    it->second->lcm_sub = nullptr;
    reader_id = it->second->reader_id;
    exact_channel = it->second->exact_channel;
  }
  if (reader_id > 0) {
    reader_->unsubscribe(reader_id);
    return;
  }
  if (!lcm_sub) return;
  lcm_unsubscribe(lcm_, lcm_sub);
  std::lock_guard<std::mutex> lock(filter_mutex_);
  if (exact_channel.empty())
    --pattern_subscriptions_;
  else if (--exact_channels_[exact_channel] <= 0)
    exact_channels_.erase(exact_channel);
  refresh_channel_filter();
}

void LcmBus::set_queue_capacity(SubscriptionId id, int messages) {
  lcm_subscription_t* lcm_sub = nullptr;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = subs_.find(id);
    if (it != subs_.end()) lcm_sub = it->second->lcm_sub;
  }
  // Outside mutex_, as in subscribe_pattern (LCM takes its own lock).
  if (lcm_sub && messages > 0) lcm_subscription_set_queue_capacity(lcm_sub, messages);
}

Result<void> LcmBus::start() {
  if (!lcm_) return error("lcm: not connected");
  if (thread_.joinable()) return {};
  stop_ = false;
  thread_ = std::thread([this] { run(); });
  if (reader_) reader_->start();
  return {};
}

void LcmBus::stop() {
  stop_ = true;
  if (reader_) reader_->stop();
  if (thread_.joinable()) thread_.join();
}

void LcmBus::run() {
  make_this_thread_batch();  // woken by LCM's receive thread; the handlers only decode and enqueue
  while (!stop_.load()) lcm_handle_timeout(lcm_, 50);
}

}  // namespace tunesim::transport
