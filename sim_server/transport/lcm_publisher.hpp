#pragma once
// A publish-only Bus on an LCM URL, for large messages sent from low-priority threads (the
// daemon's frames). LCM holds one transmit lock per instance while it sends every fragment of a
// message, so a frame published on the main bus by a thread that gets no CPU (the SCHED_IDLE PNG
// thread) would hold back the sim thread's next STATE; this bus has its own instance, so its own
// lock and send socket. It never opens a receive socket, so it gets no copy of the group's
// traffic: subscribe() refuses (-1), start() and stop() do nothing.
#include <memory>
#include <string>

#include "sim_server/transport/bus.hpp"
#include "sim_server/transport/bus_factory.hpp"

typedef struct _lcm_t lcm_t;

namespace tunesim::transport {

class LcmPublisher final : public Bus {
 public:
  // The publisher on url (empty: default_lcm_url()), or why LCM refused it.
  static Result<std::unique_ptr<LcmPublisher>> open(const std::string& url);
  ~LcmPublisher() override;
  Result<void> publish(std::string_view channel, const void* data, size_t size) override;
  SubscriptionId subscribe(const std::string&, Handler) override { return -1; }
  SubscriptionId subscribe_pattern(const std::string&, Handler) override { return -1; }
  void unsubscribe(SubscriptionId) override {}
  Result<void> start() override { return {}; }
  void stop() override {}
  std::string kind() const override { return "lcm"; }
  std::string endpoint() const override { return url_; }

 private:
  explicit LcmPublisher(std::string url) : url_(std::move(url)) {}
  std::string url_;
  lcm_t* lcm_ = nullptr;
};

// For LCM: an LcmPublisher on the options' URL, signed like make_bus's bus. For DDS (per-writer
// locks): nullptr, publish on the main bus. Invalid options or no LCM instance: the error.
Result<std::unique_ptr<Bus>> make_publisher_bus(const TransportOptions& o);

}  // namespace tunesim::transport
