// The shipped data/dds/cyclonedds-loopback.xml is the configuration the buses use (so a
// third-party DDS tool given it sees exactly tunesim's host-local domain), and --dds-interface
// checks its address.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "sim_server/transport/dds_config.hpp"

namespace tunesim::transport {
namespace {

TEST(DdsConfig, ShippedLoopbackFileIsTheBuiltInConfiguration) {
  std::ifstream f(std::string(TUNESIM_SOURCE_DIR) + "/data/dds/cyclonedds-loopback.xml");
  ASSERT_TRUE(f) << "data/dds/cyclonedds-loopback.xml missing";
  std::stringstream ss;
  ss << f.rdbuf();
  // Comments and the whitespace between tags carry no configuration.
  std::string text = std::regex_replace(ss.str(), std::regex("<!--[\\s\\S]*?-->"), "");
  text = std::regex_replace(text, std::regex(">\\s+<"), "><");
  text = std::regex_replace(text, std::regex("^\\s+|\\s+$"), "");
  EXPECT_EQ(text, dds_loopback_config_xml());
}

TEST(DdsConfig, InterfaceAddressMustBeIpv4) {
  EXPECT_TRUE(validate_dds_interface("192.0.2.1").ok());
  const auto eth0 = validate_dds_interface("eth0");
  ASSERT_FALSE(eth0);
  EXPECT_EQ(eth0.error().message,
            "dds-interface = 'eth0' is not an IPv4 address of this host's interface (e.g. 192.168.1.20)");
  EXPECT_EQ(eth0.error().field, "dds-interface");
  EXPECT_EQ(eth0.error().value, "eth0");
  EXPECT_FALSE(validate_dds_interface("1.2.3.4\"/><x").ok()) << "nothing reaches the XML unchecked";
  EXPECT_NE(dds_interface_config_xml("192.0.2.1").find("<NetworkInterface address=\"192.0.2.1\"/>"), std::string::npos);
}

}  // namespace
}  // namespace tunesim::transport
