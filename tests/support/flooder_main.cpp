// tunesim-test-flooder: one publisher of INPUT as fast as it can, in a process of its own (as a
// hostile client is), for the overload tests and benches. Prints "sent N failed M" at the end:
// N publishes accepted by the transport, M refused (over DDS: the writer's history stayed full
// for its blocking time, i.e. the reader held it back).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include <tunesim/input_t.hpp>

#include "sim_server/transport/auth.hpp"
#include "sim_server/transport/bus_factory.hpp"
#include "sim_server/transport/lcm_codec.hpp"

int main(int argc, char** argv) {
  if (argc != 7) {
    std::fprintf(stderr,
                 "usage: tunesim-test-flooder lcm|dds LCM_URL|DDS_DOMAIN KEY_FILE CHANNEL CLIENT_ID SECONDS\n"
                 "Publishes INPUT on CHANNEL, signed with KEY_FILE, as fast as it can for SECONDS.\n");
    return 2;
  }
  namespace transport = tunesim::transport;
  transport::TransportOptions o;
  o.transport = argv[1];
  if (o.transport == "lcm") o.lcm_url = argv[2];
  else o.dds_domain = std::atoi(argv[2]);
  auto key = transport::load_key_file(argv[3], false);
  if (!key) {
    std::fprintf(stderr, "tunesim-test-flooder: %s\n", key.error().message.c_str());
    return 1;
  }
  o.sign_key = *key;
  auto made = transport::make_bus(o);
  if (!made) {
    std::fprintf(stderr, "tunesim-test-flooder: %s\n", made.error().message.c_str());
    return 1;
  }
  std::unique_ptr<transport::Bus> bus = std::move(*made);
  const std::string channel = argv[4];
  tunesim::input_t in{};
  in.client_id = argv[5];
  in.value_mask = tunesim::input_t::THROTTLE | tunesim::input_t::STEER;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(std::atof(argv[6]));
  long long sent = 0, failed = 0;
  for (int64_t n = 0; (n & 63) != 0 || std::chrono::steady_clock::now() < end; ++n) {
    in.seq = n;
    in.throttle = static_cast<double>(n % 100) / 100.0;
    if (transport::publish_message(*bus, channel, in).ok()) ++sent;
    else ++failed;
  }
  std::printf("sent %lld failed %lld\n", sent, failed);
  return 0;
}
