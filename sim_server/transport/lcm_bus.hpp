#pragma once
// Bus over LCM (UDP multicast). The default URL is host-local (ttl=0) with a 4 MB receive
// buffer, which must not exceed net.core.rmem_max (see default_lcm_url()).
#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "sim_server/transport/bus.hpp"

typedef struct _lcm_t lcm_t;
typedef struct _lcm_subscription_t lcm_subscription_t;

namespace tunesim::transport {

constexpr const char* kDefaultLcmGroup = "udpm://239.255.76.67:7667";
constexpr int kDefaultLcmRecvBufBytes = 4 * 1024 * 1024;
constexpr int kLcmSubscriptionQueueCapacity = 100000;  // messages waiting for the handler
// udpm://239.255.76.67:<port>?ttl=0&recv_buf_size=<min(4 MB, rmem_max)>
std::string lcm_url_for_port(int port);
std::string default_lcm_url();

// lcm_publish with the checks and error text every LCM bus gives (LcmBus, LcmPublisher).
Result<void> lcm_publish_checked(lcm_t* lcm, std::string_view channel, const void* data, size_t size);

class LcmControlReader;

struct LcmBusOptions {
  // Unless set, a udpm URL receives only datagrams whose source is an address of this host
  // (lcm_source_filter.hpp).
  bool allow_remote = false;
  // udpm: exact channels read by a batched reader with a per-source rate limit beside LCM's
  // own receive (lcm_control_reader.hpp; the daemon's INPUT, REQUEST, FRAME_REQUEST). Their
  // handlers run on that reader's thread, the others' on the bus thread: two handlers may run
  // at once only when one is on such a channel and the other is not.
  std::vector<std::string> batched_channels;
  double batched_source_rate_hz = 4000;  // per sender (address, port), before decode
  double batched_source_burst = 200;
  std::function<void(const std::string& reason, int64_t n)> on_drop;  // the reader's drops
};

// On udpm URLs the receive socket carries a kernel channel filter (lcm_channel_filter.hpp)
// that mirrors the subscriptions: while every subscription is an exact channel, only short
// messages on those channels and fragments are queued (a client never queues an INPUT flood);
// a pattern subscription (spy, record) lets everything through.
class LcmBus final : public Bus {
 public:
  // The bus on url (empty: default_lcm_url()), not started, or why it cannot be opened.
  static Result<std::unique_ptr<LcmBus>> open(const std::string& url, LcmBusOptions options = {});
  ~LcmBus() override;
  Result<void> publish(std::string_view channel, const void* data, size_t size) override;
  SubscriptionId subscribe(const std::string& channel, Handler handler) override;
  SubscriptionId subscribe_pattern(const std::string& pattern, Handler handler) override;
  void unsubscribe(SubscriptionId id) override;
  void set_queue_capacity(SubscriptionId id, int messages) override;
  Result<void> start() override;
  void stop() override;
  std::string kind() const override { return "lcm"; }
  std::string endpoint() const override { return url_; }

  struct Subscription;

 private:
  LcmBus(std::string url, LcmBusOptions options);
  Result<void> init();  // creates the LCM instance, finds and filters its receive socket
  void run();
  SubscriptionId add_lcm_subscription(const std::string& pattern, Handler handler, const std::string& exact_channel);
  void refresh_channel_filter();  // under filter_mutex_

  std::string url_;
  LcmBusOptions options_;
  int recv_fd_ = -1;  // LCM's receive socket, found after it opened (-1: not found, no channel filter)
  std::vector<uint32_t> local_addresses_;
  std::mutex filter_mutex_;
  std::map<std::string, int> exact_channels_;  // subscriptions per exact channel
  int pattern_subscriptions_ = 0;
  std::unique_ptr<LcmControlReader> reader_;
  lcm_t* lcm_ = nullptr;
  std::mutex mutex_;
  std::map<SubscriptionId, std::unique_ptr<Subscription>> subs_;  // kept until destruction
  SubscriptionId next_id_ = 1;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace tunesim::transport
