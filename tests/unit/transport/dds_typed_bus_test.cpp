// DdsBus with typed topics over real Cyclone DDS: a well-formed message of every channel's type
// arrives byte for byte (so its tag verifies) at exact and pattern subscribers, and travels as
// a typed sample on the topic named after the channel (a plain DDS reader of the idlc C type
// sees its fields); the first message of a channel's new writer is not lost once the two
// participants know each other; a signed message still verifies after the trip.
#include <dds/dds.h>
#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <thread>

#include <tunesim/events_t.hpp>
#include <tunesim/frame_request_t.hpp>
#include <tunesim/frame_t.hpp>
#include <tunesim/input_ack_t.hpp>
#include <tunesim/input_t.hpp>
#include <tunesim/reply_t.hpp>
#include <tunesim/request_t.hpp>
#include <tunesim/state_t.hpp>
#include <tunesim/status_t.hpp>
#include <tunesim/tuning_t.hpp>

#include "sim_server/transport/auth.hpp"
#include "sim_server/transport/bus_factory.hpp"
#include "sim_server/transport/lcm_codec.hpp"
#include "tunesim_types.h"

namespace tunesim::transport {
namespace {

using namespace std::chrono_literals;
using Bytes = std::vector<uint8_t>;

struct Inbox {
  std::mutex m;
  std::condition_variable cv;
  std::map<std::string, std::vector<Bytes>> got;
  Handler handler() {
    return [this](const ReceivedMessage& msg) {
      std::lock_guard<std::mutex> lock(m);
      got[std::string(msg.channel)].emplace_back(msg.data, msg.data + msg.size);
      cv.notify_all();
    };
  }
  bool wait(const std::string& ch, size_t n, std::chrono::milliseconds t) {
    std::unique_lock<std::mutex> lock(m);
    return cv.wait_for(lock, t, [&] { return got[ch].size() >= n; });
  }
  std::vector<Bytes> of(const std::string& ch) {
    std::lock_guard<std::mutex> lock(m);
    return got[ch];
  }
};

std::unique_ptr<Bus> make(int domain, std::optional<AuthKey> key = std::nullopt) {
  TransportOptions o;
  o.transport = "dds";
  o.dds_domain = domain;
  o.sign_key = key;
  auto bus = make_bus(o);
  EXPECT_TRUE(bus.ok()) << bus.error().message;
  return bus ? std::move(*bus) : nullptr;
}

// One well-formed message per channel, with strings and arrays filled.
std::map<std::string, Bytes> one_of_each() {
  std::map<std::string, Bytes> m;
  tunesim::state_t st{};
  st.tick = 1234;
  st.wheels[2].suspension_compression = 0.375;
  st.clamp_count = 1;
  st.clamp_names = {"suspension_damper"};
  st.clamp_ticks = {7};
  st.clamp_requested_n_s_per_m = {1e6};
  st.clamp_allowed_n_s_per_m = {5e5};
  m["STATE"] = encode_message(st);
  tunesim::status_t s{};
  s.instance = "ty";
  s.reason_count = 1;
  s.reasons = {"malformed.INPUT"};
  s.reason_counts = {3};
  m["STATUS"] = encode_message(s);
  tunesim::events_t ev{};
  ev.count = 1;
  ev.events.resize(1);
  ev.events[0].name = "GEAR_SHIFT";
  m["EVENTS"] = encode_message(ev);
  tunesim::input_t in{};
  in.client_id = "c";
  in.event_count = 2;
  in.events = {1, 4};
  m["INPUT"] = encode_message(in);
  tunesim::input_ack_t ack{};
  ack.client_id = "c";
  m["INPUT_ACK"] = encode_message(ack);
  tunesim::request_t rq{};
  rq.client_id = "c";
  rq.text = "suspension.damping_factor=0.7";
  m["REQUEST"] = encode_message(rq);
  tunesim::reply_t rp{};
  rp.client_id = "c";
  rp.payload_json = "{}";
  m["REPLY"] = encode_message(rp);
  tunesim::tuning_t tu{};
  tu.designer_toml = "[suspension]\n";
  m["TUNING"] = encode_message(tu);
  tunesim::frame_request_t fr{};
  fr.client_id = "c";
  m["FRAME_REQUEST"] = encode_message(fr);
  tunesim::frame_t f{};
  f.size = 3;
  f.data = {1, 2, 3};
  m["FRAME"] = encode_message(f);
  return m;
}

// Until sub has seen a probe from pub on an untyped channel: both participants know each other.
void Discover(Bus& pub, Inbox& box, const std::string& probe_channel) {
  const Bytes probe = {9};
  for (int i = 0; i < 100 && box.of(probe_channel).empty(); ++i) {
    (void)pub.publish(probe_channel, probe.data(), probe.size());
    box.wait(probe_channel, 1, 100ms);
  }
  ASSERT_FALSE(box.of(probe_channel).empty()) << "the buses never discovered each other";
}

TEST(DdsTypedBus, EveryChannelsMessageArrivesByteForByteOnItsTypedTopic) {
  auto pub = make(40);
  auto sub = make(40);
  ASSERT_TRUE(pub && sub);
  Inbox exact, pattern;
  const auto msgs = one_of_each();
  for (const auto& [name, bytes] : msgs) sub->subscribe("TUNESIM/ty/" + name, exact.handler());
  sub->subscribe("TUNESIM/ty/PROBE", exact.handler());
  ASSERT_GE(sub->subscribe_pattern("TUNESIM/ty/.*", pattern.handler()), 0);
  ASSERT_EQ(sub->start().message(), "");
  Discover(*pub, exact, "TUNESIM/ty/PROBE");

  // A plain DDS reader of the C type on the channel's topic: what DDS-native tools see.
  const dds_entity_t dp = dds_create_participant(40, nullptr, nullptr);
  ASSERT_GT(dp, 0);
  const dds_entity_t topic = dds_create_topic(dp, &tunesim_state_t_desc, "TUNESIM/ty/STATE", nullptr, nullptr);
  ASSERT_GT(topic, 0) << dds_strretcode(topic);
  const dds_entity_t reader = dds_create_reader(dp, topic, nullptr, nullptr);
  ASSERT_GT(reader, 0);

  for (int round = 0; round < 30; ++round) {
    bool all = true;
    for (const auto& [name, bytes] : msgs) {
      if (!exact.of("TUNESIM/ty/" + name).empty() && !pattern.of("TUNESIM/ty/" + name).empty()) continue;
      all = false;
      ASSERT_EQ(pub->publish("TUNESIM/ty/" + name, bytes.data(), bytes.size()).message(), "");
    }
    if (all) break;
    std::this_thread::sleep_for(100ms);
  }
  for (const auto& [name, bytes] : msgs) {
    const std::string ch = "TUNESIM/ty/" + name;
    ASSERT_FALSE(exact.of(ch).empty()) << ch << " never arrived at the exact subscriber";
    ASSERT_FALSE(pattern.of(ch).empty()) << ch << " never arrived at the pattern subscriber";
    for (const Bytes& b : exact.of(ch)) EXPECT_TRUE(b == bytes) << ch << " changed on the way";
    for (const Bytes& b : pattern.of(ch)) EXPECT_TRUE(b == bytes) << ch << " changed on the way";
  }

  bool seen = false;
  for (int i = 0; i < 50 && !seen; ++i) {
    const Bytes& st = msgs.at("STATE");
    (void)pub->publish("TUNESIM/ty/STATE", st.data(), st.size());
    std::this_thread::sleep_for(50ms);
    void* samples[4] = {nullptr};
    dds_sample_info_t infos[4];
    const int n = dds_take(reader, samples, infos, 4, 4);
    for (int k = 0; k < n; ++k) {
      if (!infos[k].valid_data) continue;
      const auto* s = static_cast<const tunesim_state_t*>(samples[k]);
      EXPECT_EQ(s->tick, 1234);
      EXPECT_EQ(s->wheels[2].suspension_compression, 0.375);
      ASSERT_EQ(s->clamp_names._length, 1u);
      EXPECT_STREQ(s->clamp_names._buffer[0], "suspension_damper");
      seen = true;
    }
    if (n > 0) dds_return_loan(reader, samples, n);
  }
  EXPECT_TRUE(seen) << "no tunesim_state_t sample on topic TUNESIM/ty/STATE";
  dds_delete(dp);
}

TEST(DdsTypedBus, FirstMessageOfANewChannelWriterIsDelivered) {
  // Requests and replies are sent once and retried only after a timeout: the typed writer a
  // channel gets on its first publish must not lose that first message.
  auto pub = make(41);
  auto sub = make(41);
  ASSERT_TRUE(pub && sub);
  Inbox box;
  const auto msgs = one_of_each();
  for (const char* name : {"REPLY", "INPUT_ACK", "EVENTS", "REQUEST"}) sub->subscribe(std::string("TUNESIM/fw/") + name, box.handler());
  sub->subscribe("TUNESIM/fw/PROBE", box.handler());
  ASSERT_EQ(sub->start().message(), "");
  Discover(*pub, box, "TUNESIM/fw/PROBE");
  for (const char* name : {"REPLY", "INPUT_ACK", "EVENTS", "REQUEST"}) {
    const std::string ch = std::string("TUNESIM/fw/") + name;
    const Bytes& b = msgs.at(name);
    ASSERT_EQ(pub->publish(ch, b.data(), b.size()).message(), "");  // once
    EXPECT_TRUE(box.wait(ch, 1, 3000ms)) << "the first " << name << " on a new writer was lost";
  }
}

TEST(DdsTypedBus, SignedMessagesStillVerifyAfterTheTrip) {
  AuthKey key{};
  for (size_t i = 0; i < key.bytes.size(); ++i) key.bytes[i] = static_cast<uint8_t>(i * 7 + 1);
  auto pub = make(42, key);  // signs every message it publishes
  auto sub = make(42);
  ASSERT_TRUE(pub && sub);
  Inbox box;
  sub->subscribe("TUNESIM/sg/INPUT", box.handler());
  ASSERT_EQ(sub->start().message(), "");
  tunesim::input_t in{};
  in.client_id = "signer";
  in.event_count = 1;
  in.events = {2};
  const Bytes bytes = encode_message(in);
  for (int i = 0; i < 50 && box.of("TUNESIM/sg/INPUT").empty(); ++i) {
    (void)pub->publish("TUNESIM/sg/INPUT", bytes.data(), bytes.size());
    box.wait("TUNESIM/sg/INPUT", 1, 100ms);
  }
  const auto got = box.of("TUNESIM/sg/INPUT");
  ASSERT_FALSE(got.empty());
  MessageAuth auth(key);
  for (const Bytes& b : got) {
    ASSERT_EQ(b.size(), bytes.size());
    EXPECT_EQ(auth.verify(b.data(), b.size()), AuthCheck::Ok) << "the tag no longer matches the bytes";
  }
}

}  // namespace
}  // namespace tunesim::transport
