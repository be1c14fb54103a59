#pragma once
// Bus over Cyclone DDS. Every channel's LCM bytes travel in one generic topic type
// (tunesim_dds::Envelope {channel, payload}); three topics of that type carry the three QoS
// classes of dds_qos.hpp. Subscriptions filter on the channel name locally. The domain is
// host-local (dds_config.hpp) unless CYCLONEDDS_URI is set, which then configures it.
#include <array>
#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "sim_server/transport/bus.hpp"
#include "sim_server/transport/dds_qos.hpp"

namespace tunesim::transport {

class DdsBus final : public Bus {
 public:
  // domain_id in [0, 230]. Empty *error on success; the bus is unusable otherwise.
  // interface_address: empty = host-local (dds_config.hpp); CYCLONEDDS_URI, when set, wins.
  DdsBus(int domain_id, std::string* error, const std::string& interface_address = "");
  ~DdsBus() override;
  std::string publish(std::string_view channel, const void* data, size_t size) override;
  SubscriptionId subscribe(const std::string& channel, Handler handler) override;
  SubscriptionId subscribe_pattern(const std::string& pattern, Handler handler) override;
  void unsubscribe(SubscriptionId id) override;
  std::string start() override;
  void stop() override;
  std::string kind() const override { return "dds"; }
  // Printed after kind(), so logs read "dds domain 201".
  std::string endpoint() const override { return "domain " + std::to_string(domain_id_); }

 private:
  struct Subscription {
    Handler handler;
    bool exact = true;
    std::string channel;
    std::regex pattern;
    std::atomic<bool> active{true};
  };
  SubscriptionId add(std::unique_ptr<Subscription> sub, int qos_mask);
  void ensure_reader(DdsQosClass c);
  void run();
  void dispatch(const char* channel, const uint8_t* data, size_t size);

  int domain_id_;
  int32_t participant_ = 0;
  int32_t waitset_ = 0;
  int32_t guard_ = 0;
  std::array<int32_t, kDdsQosClassCount> topics_{};
  std::array<int32_t, kDdsQosClassCount> writers_{};
  std::array<int32_t, kDdsQosClassCount> readers_{};
  std::mutex mutex_;
  std::map<SubscriptionId, std::unique_ptr<Subscription>> subs_;  // kept until destruction
  SubscriptionId next_id_ = 1;
  uint64_t generation_ = 0;  // bumped on (un)subscribe; invalidates match_cache_
  std::map<std::string, std::pair<uint64_t, std::vector<Subscription*>>> match_cache_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace tunesim::transport
