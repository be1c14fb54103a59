#include "sim_server/transport/signing_bus.hpp"

#include <cstring>
#include <vector>

namespace tunesim::transport {

SigningBus::SigningBus(std::unique_ptr<Bus> inner, const AuthKey& key, bool ordered)
    : inner_(std::move(inner)), auth_(key), ordered_(ordered) {}

Result<void> SigningBus::publish(std::string_view channel, const void* data, size_t size) {
  std::vector<uint8_t> bytes(size);
  if (size > 0) std::memcpy(bytes.data(), data, size);
  std::unique_lock<std::mutex> lock(publish_mutex_, std::defer_lock);
  if (ordered_) lock.lock();
  auth_.sign(bytes.data(), bytes.size(), counter_.next());
  return inner_->publish(channel, bytes.data(), bytes.size());
}

}  // namespace tunesim::transport
