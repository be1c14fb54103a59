#pragma once
// The message bus: publish bytes on a named channel, subscribe to a channel or a regex
// pattern of channels; handlers run on the bus's own receive thread (start() / stop()).
// Implementations: LcmBus (UDP multicast) and DdsBus (Cyclone DDS). The bytes are LCM-encoded
// messages on both, so every message and feature works on either.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "sim_server/util/result.hpp"

namespace tunesim::transport {

// One received message; data is valid only during the handler call.
struct ReceivedMessage {
  std::string_view channel;
  const uint8_t* data = nullptr;
  size_t size = 0;
  int64_t receive_time_ns = 0;  // CLOCK_MONOTONIC when it reached this host (LCM: the kernel's
                                // stamp; DDS: when taken), so queueing delay counts in its age
};

using Handler = std::function<void(const ReceivedMessage&)>;
using SubscriptionId = int;

class Bus {
 public:
  virtual ~Bus() = default;
  // Thread-safe. The Error says why it failed.
  virtual Result<void> publish(std::string_view channel, const void* data, size_t size) = 0;
  // Thread-safe; handlers run on the bus thread, one message at a time, in arrival order.
  virtual SubscriptionId subscribe(const std::string& channel, Handler handler) = 0;
  // pattern: ECMAScript regex that must match the whole channel name (as LCM does).
  virtual SubscriptionId subscribe_pattern(const std::string& pattern, Handler handler) = 0;
  virtual void unsubscribe(SubscriptionId id) = 0;
  // Bounds the messages waiting for this subscription's handler; beyond it the transport drops
  // new arrivals (LCM: per subscription; DDS: reader history, shared by its QoS class). > 0.
  virtual void set_queue_capacity(SubscriptionId id, int messages) {}
  // Starts the receive thread; the Error says why it failed.
  virtual Result<void> start() = 0;
  // Stops and joins the receive thread (returns within ~100 ms); no handler runs afterwards.
  virtual void stop() = 0;
  virtual std::string kind() const = 0;      // "lcm" or "dds"
  virtual std::string endpoint() const = 0;  // LCM URL or "domain N" (DDS); printed after kind()
};

// CLOCK_MONOTONIC in ns (the transport stamps receive times with it).
int64_t monotonic_ns();

}  // namespace tunesim::transport
