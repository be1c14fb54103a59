#pragma once
// A Bus that stamps every message it publishes with a fresh auth_counter and its HMAC tag
// (auth.hpp), then hands it to the wrapped bus. Subscriptions pass through unchanged: the
// receiver decides what to verify. Messages too short to hold a trailer go out as they are.
#include <memory>
#include <mutex>

#include "sim_server/transport/auth.hpp"
#include "sim_server/transport/bus.hpp"

namespace tunesim::transport {

class SigningBus final : public Bus {
 public:
  // ordered: sign and publish under one lock, so counters leave in increasing order even when
  // several threads publish (a client's receiver rejects nothing, but a server's replay window
  // would reject a counter overtaken by a later one). Servers publish unordered (no lock).
  SigningBus(std::unique_ptr<Bus> inner, const AuthKey& key, bool ordered);
  Result<void> publish(std::string_view channel, const void* data, size_t size) override;
  SubscriptionId subscribe(const std::string& channel, Handler handler) override {
    return inner_->subscribe(channel, std::move(handler));
  }
  SubscriptionId subscribe_pattern(const std::string& pattern, Handler handler) override {
    return inner_->subscribe_pattern(pattern, std::move(handler));
  }
  void unsubscribe(SubscriptionId id) override { inner_->unsubscribe(id); }
  Result<void> start() override { return inner_->start(); }
  void stop() override { inner_->stop(); }
  std::string kind() const override { return inner_->kind(); }
  std::string endpoint() const override { return inner_->endpoint(); }

 private:
  std::unique_ptr<Bus> inner_;
  MessageAuth auth_;
  AuthCounter counter_;
  bool ordered_;
  std::mutex publish_mutex_;
};

}  // namespace tunesim::transport
