// validate_server_options: every bad option is reported (not only the first), each as an Error
// whose message reads as before and whose field / value / range name the option.
#include <gtest/gtest.h>

#include "sim_server/app/server_options.hpp"

namespace tunesim::app {
namespace {

TEST(ServerOptions, DefaultsAreValid) { EXPECT_TRUE(validate_server_options(ServerOptions{}).empty()); }

TEST(ServerOptions, EveryProblemIsReportedWithItsParts) {
  ServerOptions o;
  o.nice = 25;
  o.mode = "warp";
  o.history_budget_mb = 4;
  const std::vector<Error> errors = validate_server_options(o);
  ASSERT_EQ(errors.size(), 3u);
  // In the order they are checked: mode, then nice, then history-budget-mb.
  EXPECT_EQ(errors[0].message, "mode = 'warp' is not one of: realtime, factor, max");
  EXPECT_EQ(errors[0].field, "mode");
  EXPECT_EQ(errors[0].value, "warp");
  EXPECT_EQ(errors[1].message, "nice = 25 out of range [-20, 19]");
  EXPECT_EQ(errors[1].field, "nice");
  EXPECT_EQ(errors[1].value, "25");
  EXPECT_EQ(errors[1].range, "[-20, 19]");
  EXPECT_EQ(errors[2].message, "history-budget-mb = 4 out of range [8, 65536]");
  EXPECT_EQ(errors[2].range, "[8, 65536]");
}

TEST(ServerOptions, TransportProblemsComeFromTheTransportCheck) {
  ServerOptions o;
  o.transport.transport = "dds";
  o.transport.dds_domain = 231;  // one past the DDSI port-mapping limit of 230
  const std::vector<Error> errors = validate_server_options(o);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].message, "dds-domain = 231 out of range [0, 230]");
  EXPECT_EQ(errors[0].field, "dds-domain");
  EXPECT_EQ(errors[0].value, "231");
}

}  // namespace
}  // namespace tunesim::app
