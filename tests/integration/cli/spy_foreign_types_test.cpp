// `tunesim spy --lcm-types` monitors a type that is not tunesim's: another program publishes
// station.weather_t (tests/integration/cli/foreign/weather_t.lcm, encoded by lcm-gen's C++), and
// spy, given only that .lcm file, names the type and decodes its fields, nested structs included.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>
#include <station/weather_t.hpp>

#include "tests/support/child_process.hpp"

namespace tunesim::test {
namespace {

const std::string kBin = TUNESIM_BIN_DIR;
const std::string kLcm = std::string(TUNESIM_SOURCE_DIR) + "/tests/integration/cli/foreign/weather_t.lcm";
const std::string kUrl = "udpm://239.255.76.67:7870?ttl=0";

// Publishes a weather_t on STATION/WEATHER every 20 ms until stopped.
class Publisher {
 public:
  Publisher() : lcm_(kUrl), thread_([this] { run(); }) {}
  ~Publisher() {
    stop_ = true;
    thread_.join();
  }
  bool good() { return lcm_.good(); }

 private:
  void run() {
    station::weather_t w;
    w.count = 2;
    w.readings.resize(2);
    w.readings[0].sensor = "roof";
    w.readings[0].value = 21.5;
    w.readings[1].sensor = "cellar";
    w.readings[1].value = -3.25;
    w.raining = true;
    for (int64_t i = 0; !stop_; ++i) {
      w.utime = i;
      lcm_.publish("STATION/WEATHER", &w);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  lcm::LCM lcm_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

ProcessResult spy(const std::vector<std::string>& extra) {
  std::vector<std::string> argv = {kBin + "/tunesim", "--lcm-url", kUrl, "--json", "spy", "--once", "--duration", "1.0",
                                   "--pattern", "STATION/.*", "--channel", "STATION/WEATHER"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return run_process(argv, 20);
}

TEST(SpyForeignTypes, DecodesATypeFromItsLcmFile) {
  Publisher pub;
  ASSERT_TRUE(pub.good());
  ProcessResult r = spy({"--lcm-types", kLcm});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const nlohmann::json* ch = nullptr;
  for (const auto& c : j["channels"])
    if (c["channel"] == "STATION/WEATHER") ch = &c;
  ASSERT_NE(ch, nullptr) << r.out;
  EXPECT_EQ((*ch)["type"], "station.weather_t");
  EXPECT_EQ((*ch)["undecodable"], 0);
  EXPECT_GT((*ch)["count"].get<int>(), 10) << "50 Hz for 1 s";
  const auto& latest = (*ch)["latest"];
  EXPECT_EQ(latest["count"], 2);
  EXPECT_EQ(latest["readings"][0]["sensor"], "roof");
  EXPECT_EQ(latest["readings"][0]["value"], 21.5);
  EXPECT_EQ(latest["readings"][1]["sensor"], "cellar");
  EXPECT_EQ(latest["readings"][1]["value"], -3.25);
  EXPECT_EQ(latest["raining"], true);
}

TEST(SpyForeignTypes, WithoutTheFileTheTypeIsUnknown) {
  Publisher pub;
  ASSERT_TRUE(pub.good());
  ProcessResult r = spy({});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["channels"].size(), 1u) << r.out;
  EXPECT_NE(j["channels"][0]["type"], "station.weather_t");
  EXPECT_GT(j["channels"][0]["undecodable"].get<int>(), 0) << r.out;
}

TEST(SpyForeignTypes, ABadLcmFileIsAUsageErrorNamingIt) {
  ProcessResult missing = spy({"--lcm-types", "/nonexistent/x.lcm"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("/nonexistent/x.lcm"), std::string::npos) << missing.err;
}

}  // namespace
}  // namespace tunesim::test
