// Spy statistics (rate, jitter, bandwidth, undecodable) and the lap summary arithmetic.
#include <gtest/gtest.h>

#include "clients/cli/lap_summary.hpp"
#include "clients/cli/spy_stats.hpp"

namespace tunesim::cli {
namespace {

TEST(SpyStats, RateJitterAndBandwidthOverTheWindow) {
  SpyStats s(2.0);
  nlohmann::ordered_json msg{{"tick", 1}};
  // 100 Hz with alternating 9 ms / 11 ms gaps: mean 10 ms, std dev 1 ms.
  int64_t t = 1'000'000'000;
  for (int i = 0; i < 101; ++i) {
    s.add("A", t, 500, "tunesim.state_t", &msg, "");
    t += (i % 2 == 0) ? 9'000'000 : 11'000'000;
  }
  s.add("A", t, 40, "", nullptr, "unknown fingerprint 0x1");
  s.update(t);
  const ChannelStats& a = s.channels().at("A");
  EXPECT_EQ(a.count, 102);
  EXPECT_EQ(a.undecodable, 1);
  EXPECT_EQ(a.type, "tunesim.state_t");
  EXPECT_NEAR(a.hz, 101.0 / (double(t - 1'000'000'000) * 1e-9), 1e-6);
  EXPECT_NEAR(a.hz, 100.0, 1.0);
  EXPECT_NEAR(a.jitter_ms, 1.0, 0.05);
  EXPECT_NEAR(a.bandwidth_bytes_per_s, (100 * 500 + 40) / (double(t - 1'000'000'000) * 1e-9), 1.0);
  EXPECT_EQ(a.last_error, "unknown fingerprint 0x1");
  // Long after the last arrival, the window is empty: rate drops to 0, counts stay.
  s.update(t + 10'000'000'000);
  EXPECT_EQ(s.channels().at("A").hz, 0.0);
  EXPECT_EQ(s.channels().at("A").count, 102);
  auto j = s.to_json(true);
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0]["latest"]["tick"], 1);
  EXPECT_NE(s.to_text("A").find("tick"), std::string::npos);
}

TEST(LapSummary, AccumulatesMaximaFractionsAndShifts) {
  LapSummary l;
  for (int i = 0; i <= 100; ++i) {
    LapSample s;
    s.tick = 1000 + 10 * i;
    s.sim_time_s = s.tick * 0.001;
    s.speed_m_per_s = i < 50 ? i * 0.5 : (100 - i) * 0.5;
    s.gear = i < 30 ? 1 : i < 60 ? 2 : 3;
    s.compression = {0.3, 0.3, 0.4 + 0.001 * i, 0.2};
    s.airborne = {i % 4 == 0, false, false, false};
    s.sliding = {false, false, i >= 90, false};
    s.blocker_hits = i >= 50 ? 3 : 2;
    l.add(s);
  }
  l.set_completed(true);
  l.add_event("GEAR_SHIFT");
  EXPECT_EQ(l.samples(), 101);
  EXPECT_EQ(l.ticks(), 1000);
  EXPECT_NEAR(l.lap_time_s(), 1.0, 1e-9);
  EXPECT_DOUBLE_EQ(l.max_speed_m_per_s(), 25.0);
  EXPECT_EQ(l.gear_shifts(), 2);
  EXPECT_NEAR(l.max_compression(2), 0.5, 1e-12);
  EXPECT_NEAR(l.airborne_fraction(0), 26.0 / 101.0, 1e-12);
  EXPECT_NEAR(l.sliding_fraction(2), 11.0 / 101.0, 1e-12);  // i = 90..100
  auto j = l.to_json();
  EXPECT_EQ(j["blocker_hits"], 1);
  EXPECT_EQ(j["max_gear"], 3);
  EXPECT_EQ(j["events"]["GEAR_SHIFT"], 1);
  EXPECT_EQ(j["wheels"][2]["wheel"], "RL");
  EXPECT_NE(l.to_text().find("lap completed"), std::string::npos);
}

// "drive ticks N" is not a lap: its summary must not claim one.
TEST(LapSummary, TicksDriveIsNotCalledALap) {
  LapSummary l;
  l.set_lap(false);
  LapSample s;
  s.tick = 0;
  l.add(s);
  s.tick = 2000;
  s.sim_time_s = 2.0;
  l.add(s);
  l.set_completed(true);
  const std::string text = l.to_text();
  EXPECT_NE(text.find("drive completed: 2.000 s (2000 ticks"), std::string::npos) << text;
  EXPECT_EQ(text.find("lap"), std::string::npos) << text;
  EXPECT_EQ(l.to_json()["kind"], "ticks");
}

}  // namespace
}  // namespace tunesim::cli
