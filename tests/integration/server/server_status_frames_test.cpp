// STATUS at 1 Hz reports rate, transport and clients; TUNING is there for late joiners; a
// FRAME_REQUEST through the real daemon returns a PNG whose size and CRC-32 check out.
#include <zlib.h>

#include <cstring>
#include <nlohmann/json.hpp>

#include "server_fixture.hpp"

namespace tunesim::testing {
namespace {

using R = tunesim::request_t;

class StatusFrameTest : public ServerTest {};

TEST_P(StatusFrameTest, StatusReportsRateTransportAndClients) {
  Start(12);
  const size_t n = c().count(c().statuses_);
  auto s1 = c().wait_for<tunesim::status_t>(c().statuses_, [](const auto&) { return true; }, 2500ms, n);
  auto s2 = c().wait_for<tunesim::status_t>(c().statuses_, [](const auto&) { return true; }, 2500ms, n + 1);
  ASSERT_TRUE(s1 && s2);
  EXPECT_EQ(s2->transport, GetParam());
  EXPECT_EQ(s2->instance, "sim");
  EXPECT_NEAR(s2->achieved_tick_rate_hz, 1000.0, 50.0);
  EXPECT_NEAR(s2->real_time_factor, 1.0, 0.05);
  EXPECT_NEAR(static_cast<double>(s2->tick - s1->tick), 1000.0, 150.0);
  EXPECT_EQ(s2->state_rate_hz, 100);
  EXPECT_GE(s2->clients_seen, 1);
  bool found = false;
  for (auto& id : s2->client_ids) found = found || id == c().client_id();
  EXPECT_TRUE(found);
  EXPECT_TRUE(s2->recording);
  EXPECT_GE(s2->tick_lateness_p99_ms, s2->tick_lateness_p50_ms);
  // STATE at 100 Hz: ticks 10 apart.
  auto v = c().snapshot(c().states_);
  ASSERT_GE(v.size(), 10u);
  int tens = 0;
  for (size_t i = 1; i < v.size(); ++i) tens += (v[i].tick - v[i - 1].tick) == 10;
  EXPECT_GE(tens, static_cast<int>(v.size()) / 2);
  auto t = c().wait_for<tunesim::tuning_t>(c().tunings_, [](const auto&) { return true; }, 2500ms);
  ASSERT_TRUE(t);
  EXPECT_NE(t->designer_toml.find("[suspension]"), std::string::npos);
  EXPECT_TRUE(nlohmann::json::parse(t->derived_json).contains("physics"));
}

TEST_P(StatusFrameTest, FrameRequestReturnsACheckedPng) {
  Start(13, {"--render", "true"});
  tunesim::frame_request_t fr{};
  fr.client_id = c().client_id();
  fr.request_id = 7;
  fr.width = 320;
  fr.height = 180;
  fr.camera = tunesim::frame_request_t::CAMERA_CHASE;
  fr.format = tunesim::frame_request_t::FORMAT_PNG;
  fr.hud = true;
  std::optional<tunesim::frame_t> f;
  for (int i = 0; i < 10 && !f; ++i) {
    (void)transport::publish_message(c().bus(), c().channel(channels::kFrameRequest), fr);
    f = c().wait_for<tunesim::frame_t>(c().frames_, [&](const auto& x) { return x.request_id == 7; }, 2000ms);
  }
  ASSERT_TRUE(f) << "no FRAME reply";
  ASSERT_TRUE(f->ok) << f->error;
  EXPECT_EQ(f->width, 320);
  EXPECT_EQ(f->height, 180);
  EXPECT_GE(f->tick, 0);
  ASSERT_EQ(static_cast<size_t>(f->size), f->data.size());
  EXPECT_EQ(static_cast<uint32_t>(f->crc32), ::crc32(0L, f->data.data(), static_cast<uInt>(f->data.size())));
  const uint8_t png_sig[8] = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a};
  ASSERT_GE(f->data.size(), 8u);
  EXPECT_EQ(std::memcmp(f->data.data(), png_sig, 8), 0);
  // Raw RGBA: width * height * 4 bytes.
  fr.request_id = 8;
  fr.format = tunesim::frame_request_t::FORMAT_RAW_RGBA;
  std::optional<tunesim::frame_t> raw;
  for (int i = 0; i < 10 && !raw; ++i) {
    (void)transport::publish_message(c().bus(), c().channel(channels::kFrameRequest), fr);
    raw = c().wait_for<tunesim::frame_t>(c().frames_, [&](const auto& x) { return x.request_id == 8; }, 2000ms);
  }
  ASSERT_TRUE(raw && raw->ok);
  EXPECT_EQ(raw->data.size(), 320u * 180u * 4u);
}

INSTANTIATE_TEST_SUITE_P(Transports, StatusFrameTest, ::testing::Values("lcm", "dds"), TransportName);

}  // namespace
}  // namespace tunesim::testing
