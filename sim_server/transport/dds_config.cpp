#include "sim_server/transport/dds_config.hpp"

#include <arpa/inet.h>

namespace tunesim::transport {

std::string dds_loopback_config_xml() {
  return "<CycloneDDS><Domain id=\"any\">"
         "<General><Interfaces><NetworkInterface address=\"127.0.0.1\"/></Interfaces>"
         "<AllowMulticast>false</AllowMulticast></General>"
         "<Discovery><ParticipantIndex>auto</ParticipantIndex>"
         "<MaxAutoParticipantIndex>120</MaxAutoParticipantIndex>"
         "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>"
         "<Internal><WriterLingerDuration>100 ms</WriterLingerDuration></Internal>"
         "</Domain></CycloneDDS>";
}

std::string dds_interface_config_xml(const std::string& ipv4_address) {
  return "<CycloneDDS><Domain id=\"any\">"
         "<General><Interfaces><NetworkInterface address=\"" + ipv4_address + "\"/></Interfaces></General>"
         "<Internal><WriterLingerDuration>100 ms</WriterLingerDuration></Internal>"
         "</Domain></CycloneDDS>";
}

Result<void> validate_dds_interface(const std::string& address) {
  in_addr a{};
  if (inet_pton(AF_INET, address.c_str(), &a) == 1) return {};
  return Error{"dds-interface = '" + address + "' is not an IPv4 address of this host's interface (e.g. 192.168.1.20)",
               "dds-interface", address, "an IPv4 address of this host"};
}

}  // namespace tunesim::transport
