// The typed DDS sample codec against the schema: for every type of msgs/*.lcm, encodings built
// from the schema with random field bits (NaN payloads, negative zero, every byte value in
// strings) go LCM bytes -> C sample -> LCM bytes unchanged, with every string length a limited
// string allows (0..64 for client_id), unlimited strings up to 100000 characters, and every
// variable array empty, at one element and at its schema limit (frame data 1920*1080*4 bytes).
// The authentication tag is an HMAC over exactly these bytes, so any difference would make
// every tagged message fail at the receiver. A sample whose size member disagrees with its
// sequence becomes bytes that the checked decoder rejects, naming the field.
#include <gtest/gtest.h>

#include <dds/dds.h>

#include <cstring>
#include <map>
#include <random>
#include <set>

#include "msgs/lcm_schema.hpp"
#include "sim_server/transport/dds_sample_codec.hpp"
#include "sim_server/transport/dds_types.hpp"
#include "tunesim_types.h"

namespace tunesim::transport {
namespace {

using msgs::LcmMember;
using msgs::LcmSchema;
using msgs::LcmStruct;

// How the builder sizes strings and variable arrays. A negative value means "the schema's
// limit" (or unlimited_cap when the schema states none).
struct Sizes {
  int64_t string_chars = 3;
  int64_t array_elements = 2;
  int64_t unlimited_cap = 100;
};

// Encodes a random message of any schema type, exactly as lcm-gen would (big-endian fields in
// order, strings as length + chars + NUL, nested structs without fingerprints).
struct Builder {
  const LcmSchema& schema;
  std::mt19937_64 rng;
  Sizes sizes;
  std::vector<uint8_t> out;

  void be(uint64_t v, int n) {
    for (int k = n - 1; k >= 0; --k) out.push_back(static_cast<uint8_t>(v >> (8 * k)));
  }
  static int width(const std::string& t) {
    if (t == "int8_t" || t == "byte" || t == "boolean") return 1;
    if (t == "int16_t") return 2;
    if (t == "int32_t" || t == "float") return 4;
    return 8;
  }
  int64_t clamp(int64_t want, int64_t limit) const {
    if (want < 0) return limit >= 0 ? limit : sizes.unlimited_cap;
    return limit >= 0 ? std::min(want, limit) : want;
  }
  void string(int64_t limit) {
    const int64_t n = clamp(sizes.string_chars, limit);
    be(static_cast<uint64_t>(n + 1), 4);
    for (int64_t k = 0; k < n; ++k) out.push_back(static_cast<uint8_t>(1 + rng() % 255));  // never NUL
    out.push_back(0);
  }
  void scalar(const LcmMember& m) {
    if (m.type == "string") return string(m.max_value);
    if (!msgs::lcm_is_primitive(m.type)) return structure(*schema.find(m.type));
    if (m.type == "boolean") return be(rng() % 2, 1);
    uint64_t bits = rng();
    if (m.type == "double" && rng() % 4 == 0) bits = 0x7ff8dead0000beefull;  // a NaN with a payload
    if (m.type == "double" && rng() % 5 == 0) bits = 0x8000000000000000ull;  // -0.0
    be(bits, width(m.type));
  }
  void structure(const LcmStruct& st) {
    std::set<std::string> sizers;
    for (const LcmMember& m : st.members)
      for (const auto& d : m.dims)
        if (d.variable) sizers.insert(d.size);
    std::map<std::string, int64_t> value;
    for (const LcmMember& m : st.members) {
      if (sizers.count(m.name)) {
        const int64_t n = clamp(sizes.array_elements, m.max_value);
        value[m.name] = n;
        be(static_cast<uint64_t>(n), width(m.type));
        continue;
      }
      int64_t count = 1;
      for (const auto& d : m.dims) count *= d.variable ? value.at(d.size) : std::stoll(d.size);
      if (m.type == "byte") {  // bulk: frame data at its limit is 8 MB
        for (int64_t k = 0; k < count; k += 8) {
          const uint64_t bits = rng();
          for (int64_t j = k; j < std::min(count, k + 8); ++j) out.push_back(static_cast<uint8_t>(bits >> (8 * (j - k))));
        }
        continue;
      }
      for (int64_t k = 0; k < count; ++k) scalar(m);
    }
  }
  std::vector<uint8_t> message(const std::string& full_name) {
    out.clear();
    be(*schema.fingerprint(full_name), 8);
    structure(*schema.find(full_name));
    return out;
  }
};

// bytes -> sample -> bytes; the bytes must first be a well-formed message (the builder's own check).
void ExpectRoundTrip(const DdsType& type, const std::vector<uint8_t>& bytes, const std::string& what) {
  auto checked = msgs::tunesim_schema().check(type.lcm_name, bytes.data(), bytes.size());
  ASSERT_TRUE(checked) << what << ": " << checked.error().message;
  void* sample = dds_alloc(type.sample_size);
  auto filled = dds_sample_from_lcm(type, bytes.data(), bytes.size(), sample);
  ASSERT_TRUE(filled) << what << ": " << filled.error().message;
  std::vector<uint8_t> back;
  dds_sample_to_lcm(type, sample, &back);
  dds_free_sample_contents(type, sample);
  dds_free(sample);
  ASSERT_EQ(back.size(), bytes.size()) << what;
  EXPECT_TRUE(back == bytes) << what << ": bytes differ";
}

TEST(DdsSampleCodec, TheTableHasEveryTypeOfTheSchemaAndEveryChannelOnce) {
  const DdsTypeTable t = dds_types();
  std::set<std::string> in_table, channels;
  for (size_t i = 0; i < t.count; ++i) {
    in_table.insert(t.types[i].lcm_name);
    EXPECT_EQ(t.types[i].fingerprint, *msgs::tunesim_schema().fingerprint(t.types[i].lcm_name));
    if (*t.types[i].channel) {
      EXPECT_TRUE(channels.insert(t.types[i].channel).second) << t.types[i].channel;
    }
  }
  for (const auto& [name, st] : msgs::tunesim_schema().structs()) EXPECT_TRUE(in_table.count(name)) << name;
  // The channels of msgs/channels.hpp, each with the type its .lcm header names.
  const std::map<std::string, std::string> want = {
      {"STATE", "tunesim.state_t"},         {"STATUS", "tunesim.status_t"},   {"EVENTS", "tunesim.events_t"},
      {"INPUT", "tunesim.input_t"},         {"INPUT_ACK", "tunesim.input_ack_t"}, {"REQUEST", "tunesim.request_t"},
      {"REPLY", "tunesim.reply_t"},         {"TUNING", "tunesim.tuning_t"},
      {"FRAME_REQUEST", "tunesim.frame_request_t"}, {"FRAME", "tunesim.frame_t"}};
  for (const auto& [ch, type] : want) {
    const DdsType* d = dds_type_for_channel("TUNESIM/sim/" + ch);
    ASSERT_NE(d, nullptr) << ch;
    EXPECT_EQ(std::string(d->lcm_name), type) << ch;
  }
  EXPECT_EQ(dds_type_for_channel("TUNESIM/sim/OTHER"), nullptr);
  EXPECT_EQ(std::string(dds_type_for_channel("TUNESIM/sim/STATE")->dds_name), "tunesim::state_t");
}

TEST(DdsSampleCodec, EveryTypeRoundTripsByteForByte) {
  const DdsTypeTable t = dds_types();
  for (size_t i = 0; i < t.count; ++i)
    for (uint64_t seed = 0; seed < 8; ++seed)
      for (int64_t elements : {0, 1, 3}) {
        Builder b{msgs::tunesim_schema(), std::mt19937_64(seed), {static_cast<int64_t>(seed * 5), elements, 100}, {}};
        ExpectRoundTrip(t.types[i], b.message(t.types[i].lcm_name),
                        std::string(t.types[i].lcm_name) + " seed " + std::to_string(seed));
      }
}

TEST(DdsSampleCodec, EveryAllowedStringLengthRoundTrips) {
  // 0..64 characters: every length a limited string allows (client_id is 1..64 chars; the
  // codec does not judge the lower bound, the daemon's validation does); unlimited strings
  // take the same lengths and then long ones.
  const DdsTypeTable t = dds_types();
  for (size_t i = 0; i < t.count; ++i) {
    for (int64_t chars = 0; chars <= 64; ++chars) {
      Builder b{msgs::tunesim_schema(), std::mt19937_64(static_cast<uint64_t>(chars)), {chars, 1, 100}, {}};
      ExpectRoundTrip(t.types[i], b.message(t.types[i].lcm_name),
                      std::string(t.types[i].lcm_name) + " strings of " + std::to_string(chars));
    }
    for (int64_t chars : {255, 256, 65535, 100000}) {
      Builder b{msgs::tunesim_schema(), std::mt19937_64(7), {chars, 1, 100}, {}};
      ExpectRoundTrip(t.types[i], b.message(t.types[i].lcm_name),
                      std::string(t.types[i].lcm_name) + " strings of " + std::to_string(chars));
    }
  }
}

TEST(DdsSampleCodec, ArraysAtTheirSchemaLimitsRoundTrip) {
  // Every variable array at the limit its size member's comment states (input events 16,
  // events 1024, STATUS reasons and client ids 64, frame data 1920*1080*4), 100 when none.
  const DdsTypeTable t = dds_types();
  for (size_t i = 0; i < t.count; ++i) {
    Builder b{msgs::tunesim_schema(), std::mt19937_64(3), {-1, -1, 100}, {}};
    const std::vector<uint8_t> bytes = b.message(t.types[i].lcm_name);
    if (std::string(t.types[i].lcm_name) == "tunesim.frame_t") {
      EXPECT_GT(bytes.size(), 1920u * 1080 * 4);
    }
    ExpectRoundTrip(t.types[i], bytes, std::string(t.types[i].lcm_name) + " at limits");
  }
}

TEST(DdsSampleCodec, MalformedBytesAndNonBooleanBytesDoNotConvert) {
  const DdsType* in = dds_type_for_channel("TUNESIM/sim/INPUT");
  ASSERT_NE(in, nullptr);
  Builder b{msgs::tunesim_schema(), std::mt19937_64(1), {5, 2, 100}, {}};
  std::vector<uint8_t> bytes = b.message(in->lcm_name);
  void* sample = dds_alloc(in->sample_size);
  auto truncated = dds_sample_from_lcm(*in, bytes.data(), bytes.size() - 1, sample);
  ASSERT_FALSE(truncated);
  EXPECT_NE(truncated.error().message.find("tunesim.input_t"), std::string::npos) << truncated.error().message;
  dds_free_sample_contents(*in, sample);
  dds_free(sample);

  // A boolean byte of 2 is well-formed LCM but cannot survive a bool: refused, named.
  Builder f{msgs::tunesim_schema(), std::mt19937_64(1), {5, 1, 100}, {}};
  std::vector<uint8_t> frame_req = f.message("tunesim.frame_request_t");
  const DdsType* fr = dds_type_for_channel("TUNESIM/sim/FRAME_REQUEST");
  // hud is the first boolean: after client_id (4 + 5 + 1), request_id 8, width 4, height 4,
  // camera 1, format 1, orbit_angle_rad 8, eye_m 24, target_m 24 and the fingerprint 8.
  const size_t hud_at = 8 + 10 + 8 + 4 + 4 + 1 + 1 + 8 + 24 + 24;
  ASSERT_LE(frame_req[hud_at], 1);
  frame_req[hud_at] = 2;
  sample = dds_alloc(fr->sample_size);
  auto not_bool = dds_sample_from_lcm(*fr, frame_req.data(), frame_req.size(), sample);
  ASSERT_FALSE(not_bool);
  EXPECT_NE(not_bool.error().message.find("hud = 2 is not a boolean"), std::string::npos) << not_bool.error().message;
  EXPECT_EQ(not_bool.error().field, "tunesim.frame_request_t.hud");
  EXPECT_EQ(not_bool.error().value, "2");
  dds_free_sample_contents(*fr, sample);
  dds_free(sample);
}

TEST(DdsSampleCodec, ASampleWhoseCountDisagreesWithItsSequenceIsMalformedBytes) {
  // What a hostile or buggy DDS writer can send: the checked decoder names the field.
  const DdsType* in = dds_type_for_channel("TUNESIM/sim/INPUT");
  tunesim_input_t s{};
  char client[] = "typed";
  uint8_t events[2] = {1, 2};
  s.client_id = client;
  s.events._buffer = events;
  s.events._length = s.events._maximum = 2;
  s.event_count = 5;
  std::vector<uint8_t> bytes;
  dds_sample_to_lcm(*in, &s, &bytes);
  auto inconsistent = msgs::tunesim_schema().check(in->lcm_name, bytes.data(), bytes.size());
  ASSERT_FALSE(inconsistent);
  EXPECT_NE(inconsistent.error().message.find("tunesim.input_t."), std::string::npos) << inconsistent.error().message;
  s.event_count = 2;  // consistent: well-formed
  dds_sample_to_lcm(*in, &s, &bytes);
  auto consistent = msgs::tunesim_schema().check(in->lcm_name, bytes.data(), bytes.size());
  EXPECT_TRUE(consistent) << consistent.error().message;
  s.event_count = 17;  // beyond the schema's [0, 16]
  s.events._length = 0;
  dds_sample_to_lcm(*in, &s, &bytes);
  auto too_many = msgs::tunesim_schema().check(in->lcm_name, bytes.data(), bytes.size());
  ASSERT_FALSE(too_many);
  EXPECT_NE(too_many.error().message.find("event_count = 17 out of range [0, 16]"), std::string::npos)
      << too_many.error().message;
  EXPECT_EQ(too_many.error().field, "tunesim.input_t.event_count");
  EXPECT_EQ(too_many.error().value, "17");
  EXPECT_EQ(too_many.error().range, "[0, 16]");
}

}  // namespace
}  // namespace tunesim::transport
