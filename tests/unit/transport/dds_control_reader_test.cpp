// DdsBus control channels over real Cyclone DDS: while one writer floods INPUT as fast as it
// can into a handler that costs 20 us a message (the daemon's decode, HMAC and admission cost a
// few us), every sample of a second writer at 100 Hz arrives, the flooder is held to a small part
// of what it sent, and every flood sample is accounted for (handed on, or counted by reason).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <chrono>
#include <map>
#include <mutex>
#include <thread>

#include <tunesim/input_t.hpp>

#include "sim_server/transport/dds_bus.hpp"
#include "sim_server/transport/lcm_codec.hpp"

namespace tunesim::transport {
namespace {

using namespace std::chrono_literals;
constexpr int kDomain = 43;
const std::string kInput = "TUNESIM/ctl/INPUT";

std::vector<uint8_t> input_of(const std::string& client, int64_t seq) {
  tunesim::input_t in{};
  in.client_id = client;
  in.seq = seq;
  in.value_mask = tunesim::input_t::THROTTLE;
  in.throttle = 0.5;
  return encode_message(in);
}

TEST(DdsControlReader, FlooderIsLimitedPerWriterAndAQuietWritersSamplesAllArrive) {
  std::mutex m;
  std::map<std::string, int64_t> drops;
  std::map<std::string, int64_t> got;  // by client id
  DdsControlOptions control;
  control.channels = {kInput};
  control.limits.rate_hz = 1000;
  control.limits.burst = 50;
  control.on_drop = [&](const std::string& reason, int64_t n) {
    std::lock_guard<std::mutex> lock(m);
    drops[reason] += n;
  };
  auto server_bus = DdsBus::open(kDomain, "", control);
  ASSERT_TRUE(server_bus) << server_bus.error().message;
  auto flooder_bus = DdsBus::open(kDomain);
  ASSERT_TRUE(flooder_bus) << flooder_bus.error().message;
  auto good_bus = DdsBus::open(kDomain);
  ASSERT_TRUE(good_bus) << good_bus.error().message;
  DdsBus& server = **server_bus;
  DdsBus& flooder = **flooder_bus;
  DdsBus& good = **good_bus;
  ASSERT_GT(server.subscribe(kInput, [&](const ReceivedMessage& msg) {
    tunesim::input_t in;
    if (!decode_message(msg, in)) return;
    const auto busy_until = std::chrono::steady_clock::now() + 20us;
    while (std::chrono::steady_clock::now() < busy_until) {
    }
    std::lock_guard<std::mutex> lock(m);
    ++got[in.client_id];
  }), 0);
  ASSERT_EQ(server.start().message(), "");
  auto count = [&](const std::string& key, std::map<std::string, int64_t>& table) {
    std::lock_guard<std::mutex> lock(m);
    return table[key];
  };
  // Discovery: until a probe of each writer has arrived (probes are not counted below).
  for (int i = 0; i < 100 && (count("probe-f", got) == 0 || count("probe-g", got) == 0); ++i) {
    const auto pf = input_of("probe-f", i), pg = input_of("probe-g", i);
    (void)flooder.publish(kInput, pf.data(), pf.size());
    (void)good.publish(kInput, pg.data(), pg.size());
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_GT(count("probe-f", got), 0);
  ASSERT_GT(count("probe-g", got), 0);
  std::this_thread::sleep_for(1200ms);  // both buckets full again (50 tokens at 1000/s: 50 ms)
  {
    std::lock_guard<std::mutex> lock(m);
    drops.clear();
  }

  std::atomic<bool> flooding{true};
  std::atomic<int64_t> flood_sent{0}, flood_failed{0};
  const auto t0 = std::chrono::steady_clock::now();
  std::thread flood([&] {
    for (int64_t i = 0; flooding; ++i) {
      const auto b = input_of("flood", i);
      if (flooder.publish(kInput, b.data(), b.size()).ok())
        ++flood_sent;
      else
        ++flood_failed;  // the writer's history stayed full for its blocking time
    }
  });
  constexpr int kGood = 30;  // 0.3 s at 100 Hz
  for (int i = 0; i < kGood; ++i) {
    const auto b = input_of("good", i);
    ASSERT_EQ(good.publish(kInput, b.data(), b.size()).message(), "");
    std::this_thread::sleep_for(10ms);
  }
  flooding = false;
  flood.join();
  const double flood_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Reliable delivery: wait until every flood sample is either handed on or counted.
  auto accounted = [&] {
    std::lock_guard<std::mutex> lock(m);
    return got["flood"] + drops["source_rate_limited.INPUT"] + drops["source_queue_full.INPUT"];
  };
  for (int i = 0; i < 200 && (accounted() < flood_sent || count("good", got) < kGood); ++i)
    std::this_thread::sleep_for(25ms);
  server.stop();

  EXPECT_EQ(count("good", got), kGood) << "the quiet writer lost samples behind the flood";
  EXPECT_EQ(accounted(), flood_sent.load()) << "flood samples neither handed on nor counted";
  // Once the reader falls behind, the bucket holds the flooder to 1000/s (+ its burst of 50,
  // + what passed before), so it gets far less than a quarter of what it sent, provided the
  // flood sent more than 10 times the bucket's rate (checked first).
  std::printf("flood: %lld sent in %.2f s, %lld handed on, %lld failed at the writer\n",
              static_cast<long long>(flood_sent.load()), flood_s, static_cast<long long>(count("flood", got)),
              static_cast<long long>(flood_failed.load()));
  EXPECT_GT(static_cast<double>(flood_sent.load()), 10 * 1000 * flood_s) << "the flood was too slow to test the limit";
  EXPECT_LT(count("flood", got) * 4, flood_sent.load());
  EXPECT_GT(count("source_rate_limited.INPUT", drops), 0);
}

}  // namespace
}  // namespace tunesim::transport
