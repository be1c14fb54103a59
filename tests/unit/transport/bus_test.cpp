// LcmBus and DdsBus over real sockets: exact and pattern subscriptions deliver the published
// bytes (and nothing else), unsubscribe stops delivery, stop() is prompt; DDS late joiners get
// STATUS / TUNING (transient-local). Each test has its own LCM port / DDS domain.
#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <tunesim/status_t.hpp>

#include "sim_server/transport/bus_factory.hpp"
#include "sim_server/transport/dds_qos.hpp"
#include "sim_server/transport/lcm_bus.hpp"
#include "sim_server/transport/lcm_codec.hpp"

namespace tunesim::transport {
namespace {

using namespace std::chrono_literals;

struct Inbox {
  std::mutex m;
  std::condition_variable cv;
  std::vector<std::pair<std::string, std::vector<uint8_t>>> got;
  Handler handler() {
    return [this](const ReceivedMessage& msg) {
      std::lock_guard<std::mutex> lock(m);
      got.emplace_back(std::string(msg.channel), std::vector<uint8_t>(msg.data, msg.data + msg.size));
      cv.notify_all();
    };
  }
  bool wait_count(size_t n, std::chrono::milliseconds t) {
    std::unique_lock<std::mutex> lock(m);
    return cv.wait_for(lock, t, [&] { return got.size() >= n; });
  }
  size_t size() {
    std::lock_guard<std::mutex> lock(m);
    return got.size();
  }
};

std::unique_ptr<Bus> make(const std::string& kind, int index) {
  TransportOptions o;
  o.transport = kind;
  o.lcm_url = lcm_url_for_port(7750 + index);
  o.dds_domain = 20 + index;
  auto bus = make_bus(o);
  EXPECT_TRUE(bus.ok()) << bus.error().message;
  return bus ? std::move(*bus) : nullptr;
}

class BusTest : public ::testing::TestWithParam<std::string> {};

// Publishes until the receiver got n messages (DDS discovery takes a moment), at most 5 s.
void publish_until(Bus& bus, Inbox& box, const std::string& ch, const std::vector<uint8_t>& bytes, size_t n) {
  for (int i = 0; i < 50 && box.size() < n; ++i) {
    ASSERT_EQ(bus.publish(ch, bytes.data(), bytes.size()).message(), "");
    box.wait_count(n, 100ms);
  }
}

TEST_P(BusTest, ExactSubscriptionDeliversTheBytesOfItsChannelOnly) {
  auto pub = make(GetParam(), 0);
  auto sub = make(GetParam(), 0);
  ASSERT_TRUE(pub && sub);
  Inbox box;
  ASSERT_GE(sub->subscribe("TUNESIM/t0/REPLY", box.handler()), 0);
  ASSERT_EQ(sub->start().message(), "");
  const std::vector<uint8_t> bytes = {0, 1, 2, 250, 255, 7};
  publish_until(*pub, box, "TUNESIM/t0/REPLY", bytes, 1);
  ASSERT_GE(box.size(), 1u);
  (void)pub->publish("TUNESIM/t0/OTHER", bytes.data(), bytes.size());
  (void)pub->publish("TUNESIM/t0/REPLY_X", bytes.data(), bytes.size());
  // Delivery marker: a REPLY sent after them. Once it is here, so is anything sent before it
  // (LCM: one socket, in order; DDS: the other topics have no reader here at all).
  const std::vector<uint8_t> marker = {77};
  publish_until(*pub, box, "TUNESIM/t0/REPLY", marker, box.size() + 1);
  std::lock_guard<std::mutex> lock(box.m);
  ASSERT_FALSE(box.got.empty());
  EXPECT_EQ(box.got.back().second, marker);
  for (auto& [ch, b] : box.got) {
    EXPECT_EQ(ch, "TUNESIM/t0/REPLY");
    EXPECT_TRUE(b == bytes || b == marker);
  }
}

TEST_P(BusTest, PatternSubscriptionMatchesWholeChannelNames) {
  auto pub = make(GetParam(), 1);
  auto sub = make(GetParam(), 1);
  ASSERT_TRUE(pub && sub);
  Inbox box;
  ASSERT_GE(sub->subscribe_pattern("TUNESIM/p1/.*", box.handler()), 0);
  ASSERT_EQ(sub->start().message(), "");
  const std::vector<uint8_t> bytes(3000, 0x5a);  // more than one small datagram's worth
  publish_until(*pub, box, "TUNESIM/p1/EVENTS", bytes, 1);
  ASSERT_GE(box.size(), 1u);
  // Every channel is published each round until the three matching ones have arrived: on DDS each
  // channel is a topic of its own whose reader the pattern creates when the topic is discovered, so
  // a sample written before that is not delivered, and one topic's delivery says nothing of
  // another's. The two non-matching channels are published as often and must never arrive.
  const std::vector<std::string> matching{"TUNESIM/p1/STATE", "TUNESIM/p1/STATUS", "TUNESIM/p1/REQUEST"};
  const std::vector<std::string> non_matching{"TUNESIM/other/STATE", "XTUNESIM/p1/STATE"};
  auto all_seen = [&] {
    std::lock_guard<std::mutex> lock(box.m);
    std::set<std::string> got;
    for (auto& [ch, b] : box.got) got.insert(ch);
    for (const std::string& ch : matching)
      if (!got.count(ch)) return false;
    return true;
  };
  for (int i = 0; i < 50 && !all_seen(); ++i) {
    for (const auto* list : {&matching, &non_matching})
      for (const std::string& ch : *list) ASSERT_EQ(pub->publish(ch, bytes.data(), bytes.size()).message(), "");
    box.wait_count(box.size() + 3, 100ms);
  }
  // Delivery marker, a matching channel published last: on LCM (one socket, in order) anything
  // published before it has been handled once it arrives.
  const std::vector<uint8_t> marker(3000, 0x6b);
  auto marker_seen = [&] {
    std::lock_guard<std::mutex> lock(box.m);
    for (auto& [ch, b] : box.got)
      if (ch == "TUNESIM/p1/MARK") return true;
    return false;
  };
  for (int i = 0; i < 50 && !marker_seen(); ++i) {
    ASSERT_EQ(pub->publish("TUNESIM/p1/MARK", marker.data(), marker.size()).message(), "");
    box.wait_count(box.size() + 1, 100ms);
  }
  ASSERT_TRUE(marker_seen());
  std::set<std::string> seen;
  {
    std::lock_guard<std::mutex> lock(box.m);
    for (auto& [ch, b] : box.got) {
      seen.insert(ch);
      EXPECT_EQ(b.size(), bytes.size());
    }
  }
  for (const std::string& ch : matching) EXPECT_TRUE(seen.count(ch)) << ch;
  for (const std::string& ch : non_matching) EXPECT_FALSE(seen.count(ch)) << ch;
  EXPECT_EQ(sub->subscribe_pattern("([unbalanced", box.handler()), -1);
}

TEST_P(BusTest, UnsubscribeStopsDeliveryAndStopIsPrompt) {
  auto pub = make(GetParam(), 2);
  auto sub = make(GetParam(), 2);
  ASSERT_TRUE(pub && sub);
  Inbox box;
  const int id = sub->subscribe("TUNESIM/u2/INPUT", box.handler());
  Inbox marks;  // a channel that stays subscribed
  ASSERT_GE(sub->subscribe("TUNESIM/u2/MARK", marks.handler()), 0);
  ASSERT_EQ(sub->start().message(), "");
  const std::vector<uint8_t> bytes = {42};
  publish_until(*pub, box, "TUNESIM/u2/INPUT", bytes, 1);
  ASSERT_GE(box.size(), 1u);
  sub->unsubscribe(id);
  const size_t n = box.size();
  for (int i = 0; i < 5; ++i) (void)pub->publish("TUNESIM/u2/INPUT", bytes.data(), bytes.size());
  // Delivery marker on the channel still subscribed, sent after the five (see the exact test).
  publish_until(*pub, marks, "TUNESIM/u2/MARK", bytes, 1);
  ASSERT_GE(marks.size(), 1u);
  EXPECT_EQ(box.size(), n);
  const auto t0 = std::chrono::steady_clock::now();
  sub->stop();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 500ms);
}

TEST_P(BusTest, ManyMessagesArriveInOrder) {
  auto pub = make(GetParam(), 3);
  auto sub = make(GetParam(), 3);
  ASSERT_TRUE(pub && sub);
  Inbox box;
  sub->subscribe("TUNESIM/m3/INPUT_ACK", box.handler());
  ASSERT_EQ(sub->start().message(), "");
  const std::vector<uint8_t> hello = {0};
  publish_until(*pub, box, "TUNESIM/m3/INPUT_ACK", hello, 1);
  const size_t base = box.size();
  for (uint32_t i = 0; i < 2000; ++i) {
    std::vector<uint8_t> b = {uint8_t(i >> 24), uint8_t(i >> 16), uint8_t(i >> 8), uint8_t(i)};
    (void)pub->publish("TUNESIM/m3/INPUT_ACK", b.data(), b.size());
    if (i % 100 == 99) std::this_thread::sleep_for(2ms);  // pacing: the receive buffer, not a wait
  }
  auto numbered = [&] {  // the 4-byte messages since base
    size_t n = 0;
    for (size_t k = base; k < box.got.size(); ++k) n += box.got[k].second.size() == 4;
    return n;
  };
  {
    std::unique_lock<std::mutex> lock(box.m);
    ASSERT_TRUE(box.cv.wait_for(lock, 5000ms, [&] { return numbered() >= 2000; })) << "got " << numbered();
  }
  std::lock_guard<std::mutex> lock(box.m);
  uint32_t expect = 0;
  for (size_t k = base; k < box.got.size(); ++k) {
    const auto& b = box.got[k].second;
    if (b.size() == 1) continue;  // a late copy of a resent hello
    ASSERT_EQ(b.size(), 4u);
    const uint32_t v = (uint32_t(b[0]) << 24) | (uint32_t(b[1]) << 16) | (uint32_t(b[2]) << 8) | b[3];
    EXPECT_EQ(v, expect++);
  }
  EXPECT_EQ(expect, 2000u);
}

INSTANTIATE_TEST_SUITE_P(Transports, BusTest, ::testing::Values("lcm", "dds"),
                         [](const auto& info) { return info.param; });

TEST(DdsBus, LateJoinerGetsTheLastStatusAndTuning) {
  auto pub = make("dds", 5);
  ASSERT_TRUE(pub);
  tunesim::status_t s{};
  s.instance = "late";
  s.tick = 1;
  ASSERT_TRUE(publish_message(*pub, "TUNESIM/late/STATUS", s).ok());
  s.tick = 2;
  ASSERT_TRUE(publish_message(*pub, "TUNESIM/late/STATUS", s).ok());
  const std::vector<uint8_t> tuning = {9, 9, 9};
  ASSERT_EQ(pub->publish("TUNESIM/late/TUNING", tuning.data(), tuning.size()).message(), "");
  // Late by construction: the writers hold these samples once publish has returned.
  auto late = make("dds", 5);
  Inbox status_box, tuning_box;
  late->subscribe("TUNESIM/late/STATUS", status_box.handler());
  late->subscribe("TUNESIM/late/TUNING", tuning_box.handler());
  ASSERT_EQ(late->start().message(), "");
  ASSERT_TRUE(status_box.wait_count(1, 5000ms)) << "late joiner did not get STATUS";
  ASSERT_TRUE(tuning_box.wait_count(1, 5000ms)) << "late joiner did not get TUNING";
  std::lock_guard<std::mutex> lock(status_box.m);
  tunesim::status_t got;
  ASSERT_TRUE(decode_message(status_box.got.back().second.data(), status_box.got.back().second.size(), got));
  EXPECT_EQ(got.tick, 2);  // keep last 1 per channel
  EXPECT_EQ(tuning_box.got.back().second, tuning);
}

TEST(DdsQos, ChannelsMapToTheirQosClass) {
  EXPECT_EQ(dds_qos_class_for_channel("TUNESIM/sim/STATE"), DdsQosClass::BestEffort);
  EXPECT_EQ(dds_qos_class_for_channel("TUNESIM/sim/STATUS"), DdsQosClass::Latched);
  EXPECT_EQ(dds_qos_class_for_channel("TUNESIM/sim/TUNING"), DdsQosClass::Latched);
  for (const char* ch : {"TUNESIM/sim/INPUT", "TUNESIM/sim/REQUEST", "TUNESIM/sim/REPLY", "TUNESIM/sim/INPUT_ACK",
                         "TUNESIM/sim/EVENTS", "TUNESIM/sim/FRAME", "TUNESIM/sim/FRAME_REQUEST"})
    EXPECT_EQ(dds_qos_class_for_channel(ch), DdsQosClass::Reliable) << ch;
}

TEST(BusFactory, InvalidOptionsAreRejectedNamingTheOption) {
  // The error's message as the user reads it (empty when the bus was made).
  auto err = [](const TransportOptions& o) {
    auto bus = make_bus(o);
    return bus ? tunesim::Error{} : bus.error();
  };
  TransportOptions o;
  o.transport = "zmq";
  EXPECT_NE(err(o).message.find("transport = 'zmq'"), std::string::npos) << err(o).message;
  EXPECT_EQ(err(o).field, "transport");
  EXPECT_EQ(err(o).value, "zmq");
  o.transport = "dds";
  o.dds_domain = 500;
  EXPECT_NE(err(o).message.find("dds-domain = 500"), std::string::npos) << err(o).message;
  EXPECT_EQ(err(o).range, "[0, 230]");
  o.transport = "lcm";
  o.lcm_url = "not a url";
  EXPECT_NE(err(o).message.find("lcm-url"), std::string::npos) << err(o).message;
  EXPECT_NE(default_lcm_url().find("ttl=0"), std::string::npos);
  EXPECT_NE(default_lcm_url().find("recv_buf_size="), std::string::npos);
}

TEST(LcmCodec, DecodeRejectsTruncatedCorruptAndTrailingBytes) {
  tunesim::status_t s{};
  s.instance = "codec";
  s.client_ids = {"a", "b"};
  s.client_count = 2;
  auto bytes = encode_message(s);
  tunesim::status_t out;
  ASSERT_TRUE(decode_message(bytes.data(), bytes.size(), out));
  EXPECT_EQ(out.client_ids, s.client_ids);
  for (size_t n : {size_t(0), size_t(7), bytes.size() / 2, bytes.size() - 1})
    EXPECT_FALSE(decode_message(bytes.data(), n, out)) << n;
  auto trailing = bytes;
  trailing.push_back(0);
  EXPECT_FALSE(decode_message(trailing.data(), trailing.size(), out));
  auto wrong_hash = bytes;
  wrong_hash[0] ^= 0xff;
  EXPECT_FALSE(decode_message(wrong_hash.data(), wrong_hash.size(), out));
  // A negative string length must not throw or crash.
  auto neg = bytes;
  neg[8] = 0xff;
  EXPECT_FALSE(decode_message(neg.data(), neg.size(), out));
  EXPECT_FALSE(decode_message(nullptr, 10, out));
}

}  // namespace
}  // namespace tunesim::transport
