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
// Control channels (DdsControlOptions: the daemon's INPUT, REQUEST, FRAME_REQUEST) have a
// reader thread of their own ("dds-control") that takes their samples as they arrive, limits
// each writer (dds_writer_queues.hpp) before anything is decoded, and runs their handlers one
// writer at a time in turn; their reader history is only a hand-over buffer.
#include <array>
#include <atomic>
#include <functional>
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
#include "sim_server/transport/dds_writer_queues.hpp"

namespace tunesim::transport {

// publish() errors start with this when a reliable writer's history was full
// (dds_writer_max_blocking_ns: at once for the daemon's channels).
inline constexpr const char* kDdsWriterFullError = "dds: writer history full";

// Channels whose samples pass a per-writer limit before their handlers (the daemon's control
// channels). Drops are reported through on_drop as "source_rate_limited.<CH>" (over the
// writer's bucket, or beyond max_writers writers) and "source_queue_full.<CH>" (the writer's
// queue was full: its oldest sample was dropped), <CH> the channel's last name component.
// The reliable envelope topic (bytes that are not a well-formed message, on any reliable
// channel) is then read by the same thread with the same per-writer limit (<CH> = "raw"), so
// malformed bytes neither bypass the limit nor reach a control handler from another thread.
struct DdsControlOptions {
  std::vector<std::string> channels;  // exact names; empty: none
  DdsWriterLimits limits;
  // A writer found over its bucket has its participant blocked in the kernel for block_s
  // (rtps_source_block.hpp), so its datagrams stop queuing in front of everyone else's; 0: none.
  double block_s = 1.0;
  std::function<void(const std::string& reason, int64_t n)> on_drop;  // control thread; may be empty
};

class DdsBus final : public Bus {
 public:
  // The bus (not started) on domain_id in [0, 230], or why it cannot be opened.
  // interface_address: empty = host-local (dds_config.hpp); CYCLONEDDS_URI, when set, wins.
  static Result<std::unique_ptr<DdsBus>> open(int domain_id, const std::string& interface_address = "",
                                              DdsControlOptions control = {});
  ~DdsBus() override;
  Result<void> publish(std::string_view channel, const void* data, size_t size) override;
  SubscriptionId subscribe(const std::string& channel, Handler handler) override;
  SubscriptionId subscribe_pattern(const std::string& pattern, Handler handler) override;
  void unsubscribe(SubscriptionId id) override;
  Result<void> start() override;
  void stop() override;
  std::string kind() const override { return "dds"; }
  // Printed after kind(), so logs read "dds domain 201".
  std::string endpoint() const override { return "domain " + std::to_string(domain_id_); }
  // Participants blocked so far (DdsControlOptions::block_s), for tests and benches.
  int64_t participants_blocked() const { return participants_blocked_.load(std::memory_order_relaxed); }

 private:
  struct TypedChannel {
    const DdsType* type = nullptr;
    int32_t topic = 0;
    int32_t writer = 0;
    int32_t reader = 0;
    int control = -1;  // index in control_.channels: read by the control thread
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
  DdsBus(int domain_id, DdsControlOptions control);
  Result<void> init(const std::string& interface_address);  // participant, topics, waitsets
  // True: written on the channel's typed topic; false: the channel has no type or the bytes are
  // not a well-formed message of it (send them in an Envelope); the error: DDS refused the write.
  Result<bool> publish_typed(const std::string& channel, const void* data, size_t size);
  void run();
  void run_control();
  // receive_time_ns 0: now.
  void dispatch(const char* channel, const uint8_t* data, size_t size, int64_t receive_time_ns = 0);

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
  std::atomic<int64_t> participants_blocked_{0};
  std::thread thread_;
  DdsControlOptions control_;
  int32_t control_waitset_ = 0;
  int32_t control_guard_ = 0;
  int32_t control_envelope_reader_ = 0;  // tunesim_raw_reliable, read by the control thread; mutex_
  std::vector<std::pair<int, int32_t>> control_readers_;  // (control channel index, reader); mutex_
  std::vector<int> cyclone_fds_;  // Cyclone's UDP sockets (opened by init), for participant blocks
  std::thread control_thread_;
};

}  // namespace tunesim::transport
