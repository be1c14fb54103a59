#include "sim_server/transport/lcm_publisher.hpp"

#include <lcm/lcm.h>

#include <climits>

#include "sim_server/transport/lcm_bus.hpp"
#include "sim_server/transport/signing_bus.hpp"

namespace tunesim::transport {

Result<std::unique_ptr<LcmPublisher>> LcmPublisher::open(const std::string& url) {
  std::unique_ptr<LcmPublisher> p(new LcmPublisher(url.empty() ? default_lcm_url() : url));
  // lcm_create opens only the send socket; the udpm receive socket waits for a subscription.
  p->lcm_ = lcm_create(p->url_.c_str());
  if (!p->lcm_) return Error{"lcm: cannot create LCM instance for URL '" + p->url_ + "'", "lcm-url", p->url_, "an LCM URL"};
  return p;
}

LcmPublisher::~LcmPublisher() {
  if (lcm_) lcm_destroy(lcm_);
}

Result<void> LcmPublisher::publish(std::string_view channel, const void* data, size_t size) {
  return lcm_publish_checked(lcm_, channel, data, size);
}

Result<std::unique_ptr<Bus>> make_publisher_bus(const TransportOptions& o) {
  if (auto v = validate_transport_options(o); !v) return v.error();
  if (o.transport != "lcm") return std::unique_ptr<Bus>();
  auto publisher = LcmPublisher::open(o.lcm_url);
  if (!publisher) return publisher.error();
  std::unique_ptr<Bus> bus = std::move(*publisher);
  if (o.sign_key) bus = std::make_unique<SigningBus>(std::move(bus), *o.sign_key, o.sign_ordered);
  return bus;
}

}  // namespace tunesim::transport
