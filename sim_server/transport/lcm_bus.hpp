#pragma once
// Bus over LCM (UDP multicast). The default URL is host-local (ttl=0) with a 4 MB receive
// buffer, which must not exceed net.core.rmem_max (see default_lcm_url()).
#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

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
std::string lcm_publish_checked(lcm_t* lcm, std::string_view channel, const void* data, size_t size);

class LcmBus final : public Bus {
 public:
  // Empty *error on success; the bus is unusable otherwise. Unless allow_remote, a udpm URL
  // receives only datagrams whose source is an address of this host (lcm_source_filter.hpp).
  LcmBus(const std::string& url, std::string* error, bool allow_remote = false);
  ~LcmBus() override;
  std::string publish(std::string_view channel, const void* data, size_t size) override;
  SubscriptionId subscribe(const std::string& channel, Handler handler) override;
  SubscriptionId subscribe_pattern(const std::string& pattern, Handler handler) override;
  void unsubscribe(SubscriptionId id) override;
  void set_queue_capacity(SubscriptionId id, int messages) override;
  std::string start() override;
  void stop() override;
  std::string kind() const override { return "lcm"; }
  std::string endpoint() const override { return url_; }

  struct Subscription;

 private:
  void run();

  std::string url_;
  lcm_t* lcm_ = nullptr;
  std::mutex mutex_;
  std::map<SubscriptionId, std::unique_ptr<Subscription>> subs_;  // kept until destruction
  SubscriptionId next_id_ = 1;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace tunesim::transport
