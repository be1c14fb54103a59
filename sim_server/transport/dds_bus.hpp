#pragma once
// Bus over Cyclone DDS with one typed topic per channel: TUNESIM/<instance>/STATE is a topic of
// that name whose type is the IDL struct generated from msgs/state_t.lcm (dds_types.hpp), so
// DDS-native tools show its fields. publish() turns the LCM bytes into a sample and the reader
// side turns samples back into the same bytes (dds_sample_codec.hpp), so the Bus API and the
// authentication tag are unchanged. Bytes that are not a well-formed message of the channel's
// type (or on a channel without one) travel as before in the generic envelope type
// (tunesim_dds::Envelope {channel, payload}) on one topic per QoS class, so receivers still see
// and count them. QoS per channel: dds_qos.hpp. Pattern subscriptions learn typed topics from
// DDS discovery (DCPSPublication) and read those whose name matches. The domain is host-local
// (dds_config.hpp) unless CYCLONEDDS_URI is set, which then configures it.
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
#include "sim_server/transport/dds_types.hpp"

namespace tunesim::transport {

// publish() errors start with this when a reliable writer's history was full
// (dds_writer_max_blocking_ns: at once for the daemon's channels).
inline constexpr const char* kDdsWriterFullError = "dds: writer history full";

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
  struct TypedChannel {
    const DdsType* type = nullptr;
    int32_t topic = 0;
    int32_t writer = 0;
    int32_t reader = 0;
  };
  struct Subscription {
    Handler handler;
    bool exact = true;
    std::string channel;
    std::regex pattern;
    std::atomic<bool> active{true};
  };
  SubscriptionId add(std::unique_ptr<Subscription> sub, int qos_mask);
  void ensure_reader(DdsQosClass c);
  // The typed topic of a channel (created on first use); nullptr when it has no type or DDS
  // refuses the name. Callers hold mutex_.
  TypedChannel* typed_channel(const std::string& channel);
  void ensure_typed_reader(const std::string& channel);
  void ensure_discovery_reader();
  void take_discovered();
  void take_typed(const std::string& channel, int32_t reader);
  bool publish_typed(const std::string& channel, const void* data, size_t size, std::string* error);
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
  std::map<std::string, TypedChannel> typed_;  // by channel name
  int32_t discovery_reader_ = 0;               // DCPSPublication, for pattern subscriptions
  std::map<std::string, std::string> discovered_;  // topic name -> type name, seen in discovery
  std::vector<uint8_t> rx_bytes_;              // bus thread: a typed sample re-encoded
  std::map<SubscriptionId, std::unique_ptr<Subscription>> subs_;  // kept until destruction
  SubscriptionId next_id_ = 1;
  uint64_t generation_ = 0;  // bumped on (un)subscribe; invalidates match_cache_
  std::map<std::string, std::pair<uint64_t, std::vector<Subscription*>>> match_cache_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace tunesim::transport
