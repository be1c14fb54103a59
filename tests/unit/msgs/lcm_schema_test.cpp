// The run-time schema decoder must agree with lcm-gen: same fingerprints as the generated C++
// types, and decoding a generated encoding gives back every field by name.
#include <gtest/gtest.h>

#include "msgs/lcm_schema.hpp"

#include "tunesim/events_t.hpp"
#include "tunesim/frame_t.hpp"
#include "tunesim/input_t.hpp"
#include "tunesim/reply_t.hpp"
#include "tunesim/request_t.hpp"
#include "tunesim/state_t.hpp"
#include "tunesim/status_t.hpp"
#include "tunesim/tuning_t.hpp"

namespace tunesim::msgs {
namespace {

template <class T>
std::vector<uint8_t> encode(const T& m) {
  std::vector<uint8_t> b(static_cast<size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

TEST(LcmSchema, ParsesConstantsArraysAndNestedTypes) {
  LcmSchema s;
  ASSERT_EQ(s.add_text("package p; struct in_t { int32_t a; }\n"
                       "struct out_t { const int8_t K = 1, L = 2; int32_t n; in_t items[n]; double v[3], w; }",
                       "t.lcm"),
            "");
  ASSERT_EQ(s.finish(), "");
  const LcmStruct* o = s.find("out_t");
  ASSERT_NE(o, nullptr);
  EXPECT_EQ(o->full_name, "p.out_t");
  ASSERT_EQ(o->members.size(), 4u);
  EXPECT_EQ(o->members[1].type, "p.in_t");
  EXPECT_TRUE(o->members[1].dims[0].variable);
  EXPECT_EQ(o->members[3].name, "w");
  EXPECT_EQ(o->constants.size(), 2u);
}

TEST(LcmSchema, ReportsSyntaxErrorsWithLine) {
  LcmSchema s;
  std::string err = s.add_text("package p;\nstruct a_t {\n int32_t x\n}", "bad.lcm");
  EXPECT_NE(err.find("bad.lcm:4"), std::string::npos) << err;
  LcmSchema u;
  ASSERT_EQ(u.add_text("struct a_t { nothere_t x; }", "u.lcm"), "");
  EXPECT_NE(u.finish().find("unknown type nothere_t"), std::string::npos);
}

TEST(LcmSchema, RejectsTruncatedAndUnknownMessages) {
  const LcmSchema& s = tunesim_schema();
  std::vector<uint8_t> junk(16, 0xAB);
  auto unknown = s.decode(junk.data(), junk.size(), nullptr);
  ASSERT_FALSE(unknown);
  EXPECT_NE(unknown.error().message.find("unknown fingerprint"), std::string::npos);
  auto truncated = s.decode(junk.data(), 3, nullptr);
  ASSERT_FALSE(truncated);
  EXPECT_NE(truncated.error().message.find("truncated"), std::string::npos);
}

TEST(LcmSchema, FingerprintsMatchGeneratedTypes) {
  const LcmSchema& s = tunesim_schema();
  EXPECT_EQ(*s.fingerprint("tunesim.state_t"), static_cast<uint64_t>(tunesim::state_t::getHash()));
  EXPECT_EQ(*s.fingerprint("tunesim.status_t"), static_cast<uint64_t>(tunesim::status_t::getHash()));
  EXPECT_EQ(*s.fingerprint("tunesim.events_t"), static_cast<uint64_t>(tunesim::events_t::getHash()));
  EXPECT_EQ(*s.fingerprint("tunesim.input_t"), static_cast<uint64_t>(tunesim::input_t::getHash()));
  EXPECT_EQ(*s.fingerprint("tunesim.request_t"), static_cast<uint64_t>(tunesim::request_t::getHash()));
  EXPECT_EQ(*s.fingerprint("tunesim.reply_t"), static_cast<uint64_t>(tunesim::reply_t::getHash()));
  EXPECT_EQ(*s.fingerprint("tunesim.tuning_t"), static_cast<uint64_t>(tunesim::tuning_t::getHash()));
  EXPECT_EQ(*s.fingerprint("tunesim.frame_t"), static_cast<uint64_t>(tunesim::frame_t::getHash()));
}

TEST(LcmSchema, DecodesStateFieldsByName) {
  tunesim::state_t st{};
  st.tick = 1234;
  st.position_m[2] = 0.75;
  st.wheels[2].in_contact = 1;
  st.wheels[3].suspension_compression = 0.4;
  st.gear = 3;
  std::vector<uint8_t> b = encode(st);
  std::string type;
  auto j = tunesim_schema().decode(b.data(), b.size(), &type);
  ASSERT_TRUE(j) << j.error().message;
  EXPECT_EQ(type, "tunesim.state_t");
  EXPECT_EQ((*j)["tick"].get<int64_t>(), 1234);
  EXPECT_DOUBLE_EQ((*j)["position_m"][2].get<double>(), 0.75);
  EXPECT_TRUE((*j)["wheels"][2]["in_contact"].get<bool>());
  EXPECT_DOUBLE_EQ((*j)["wheels"][3]["suspension_compression"].get<double>(), 0.4);
  EXPECT_EQ((*j)["gear"].get<int>(), 3);
  // One byte short is truncated, one byte extra is trailing: both undecodable.
  EXPECT_FALSE(tunesim_schema().decode(b.data(), b.size() - 1, nullptr));
  b.push_back(0);
  auto trailing = tunesim_schema().decode(b.data(), b.size(), nullptr);
  ASSERT_FALSE(trailing);
  EXPECT_NE(trailing.error().message.find("trailing"), std::string::npos);
}

TEST(LcmSchema, SummarisesLargeByteArrays) {
  tunesim::frame_t f{};
  f.client_id = "c";
  f.size = 1000;
  f.data.assign(1000, 7);
  std::vector<uint8_t> b = encode(f);
  auto j = tunesim_schema().decode(b.data(), b.size(), nullptr, 64);
  ASSERT_TRUE(j) << j.error().message;
  EXPECT_EQ((*j)["data"]["bytes"].get<int>(), 1000);
  EXPECT_EQ((*j)["client_id"].get<std::string>(), "c");
}

}  // namespace
}  // namespace tunesim::msgs
