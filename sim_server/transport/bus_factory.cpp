#include "sim_server/transport/bus_factory.hpp"

#include "sim_server/transport/dds_bus.hpp"
#include "sim_server/transport/dds_config.hpp"
#include "sim_server/transport/lcm_bus.hpp"
#include "sim_server/transport/lcm_source_filter.hpp"
#include "sim_server/transport/signing_bus.hpp"

namespace tunesim::transport {

Result<void> validate_transport_options(const TransportOptions& o) {
  if (o.transport != "lcm" && o.transport != "dds")
    return Error{"transport = '" + o.transport + "' is not one of: lcm, dds", "transport", o.transport, "lcm, dds"};
  if (o.transport == "dds" && (o.dds_domain < 0 || o.dds_domain > kMaxDdsDomain)) {
    const std::string range = "[0, " + std::to_string(kMaxDdsDomain) + "]";
    return Error{"dds-domain = " + std::to_string(o.dds_domain) + " out of range " + range, "dds-domain",
                 std::to_string(o.dds_domain), range};
  }
  if (o.transport == "dds" && !o.dds_interface.empty())
    if (auto valid = validate_dds_interface(o.dds_interface); !valid) return valid;
  if (o.transport == "lcm" && !o.lcm_url.empty() && o.lcm_url.find("://") == std::string::npos)
    return Error{"lcm-url = '" + o.lcm_url + "' is not a URL (e.g. udpm://239.255.76.67:7667?ttl=0)", "lcm-url",
                 o.lcm_url, "an LCM URL"};
  if (o.transport == "lcm" && !o.allow_remote && udpm_url_leaves_host(o.lcm_url))
    return Error{"lcm-url = '" + o.lcm_url +
                     "' has ttl > 0 (it sends to the network) but only datagrams from this host are accepted: add "
                     "--allow-remote to use it across hosts, or use ttl=0",
                 "lcm-url", o.lcm_url, "ttl=0 without --allow-remote"};
  return {};
}

Result<std::unique_ptr<Bus>> make_bus(const TransportOptions& o) {
  if (auto v = validate_transport_options(o); !v) return v.error();
  std::unique_ptr<Bus> bus;
  if (o.transport == "lcm") {
    LcmBusOptions lcm;
    lcm.allow_remote = o.allow_remote;
    lcm.batched_channels = o.lcm_batched_channels;
    lcm.on_drop = o.on_transport_drop;
    auto opened = LcmBus::open(o.lcm_url, std::move(lcm));
    if (!opened) return opened.error();
    bus = std::move(*opened);
  } else {
    DdsControlOptions control;  // the same channels, each writer limited (DdsBus)
    control.channels = o.lcm_batched_channels;
    control.on_drop = o.on_transport_drop;
    auto opened = DdsBus::open(o.dds_domain, o.dds_interface, std::move(control));
    if (!opened) return opened.error();
    bus = std::move(*opened);
  }
  if (o.sign_key) bus = std::make_unique<SigningBus>(std::move(bus), *o.sign_key, o.sign_ordered);
  return bus;
}

}  // namespace tunesim::transport
