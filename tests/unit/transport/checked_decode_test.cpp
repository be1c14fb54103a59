// The checked path every decode of received bytes takes (transport::decode_message, which walks
// the encoding against msgs/*.lcm before the generated decoder runs): hostile length fields are
// rejected with the field and value named, before any copy or allocation they ask for; limits
// stated in the schema's comments are enforced; well-formed messages still decode.
#include <gtest/gtest.h>

#include <tunesim/events_t.hpp>
#include <tunesim/frame_t.hpp>
#include <tunesim/input_t.hpp>
#include <tunesim/request_t.hpp>
#include <tunesim/state_t.hpp>
#include <tunesim/status_t.hpp>

#include "msgs/lcm_schema.hpp"
#include "sim_server/transport/lcm_codec.hpp"

namespace tunesim::transport {
namespace {

using Bytes = std::vector<uint8_t>;

void put_be32(Bytes& b, size_t at, uint32_t v) {
  for (int k = 0; k < 4; ++k) b[at + static_cast<size_t>(k)] = static_cast<uint8_t>(v >> (24 - 8 * k));
}
template <class T>
bool dec(const Bytes& b, T& out, std::string* err) {
  return decode_message(b.data(), b.size(), out, err);
}
std::string check_error(const char* type, const Bytes& b) {
  std::string err;
  EXPECT_FALSE(msgs::tunesim_schema().check(type, b.data(), b.size(), &err));
  return err;
}

// request_t layout: fingerprint 8 | client_id 4+n | request_id 8 | kind 4 | count 8 | mode 4 |
// factor 8 | tick 8 | from_tick 8 | to_tick 8 | text 4+m  (72 + n + m bytes with the NULs).
TEST(CheckedDecode, TheEightyByteRequestThatCrashedTheDaemonIsRejected) {
  tunesim::request_t r{};
  r.client_id = "attack1";
  Bytes b = encode_message(r);
  ASSERT_EQ(b.size(), 81u);  // 72 + "attack1\0" + "\0"
  b.pop_back();
  put_be32(b, 76, 0x80000000u);
  tunesim::request_t out;
  std::string err;
  EXPECT_FALSE(decode_message(b.data(), b.size(), out, &err));
  EXPECT_NE(err.find("request_t.text length = -2147483648"), std::string::npos) << err;
}

TEST(CheckedDecode, StringLengthsOutOfRangeAreRejected) {
  tunesim::request_t r{};
  r.client_id = "abc";
  r.text = "hello";
  const Bytes good = encode_message(r);
  const size_t text_at = 8 + 4 + 4 + 8 + 4 + 8 + 4 + 8 + 8 + 8 + 8;
  for (uint32_t v : {0u, 0xffffffffu, 7u, 0x7fffffffu}) {  // NUL missing, negative, too long
    Bytes b = good;
    put_be32(b, text_at, v);
    const std::string err = check_error("request_t", b);
    EXPECT_NE(err.find("request_t.text length"), std::string::npos) << v << ": " << err;
  }
  Bytes b = good;
  put_be32(b, 8, 0x40000000u);  // client_id claims 1 GiB
  EXPECT_NE(check_error("request_t", b).find("client_id length = 1073741824 exceeds"), std::string::npos);
}

// The generated decoder keeps the bytes after a NUL inside a string, its encoder stops there: a
// SAVE path "a.tsr\0../../x" would be cut. Such strings, and strings whose last byte is not
// the NUL, are malformed.
TEST(CheckedDecode, StringsWithANulInsideOrNoNulAtTheEndAreRejected) {
  tunesim::request_t r{};
  r.client_id = "abc";
  r.text = "a.tsr-../../x";
  const Bytes good = encode_message(r);
  const size_t text_chars = good.size() - r.text.size() - 1;
  Bytes inside = good;
  inside[text_chars + 5] = 0;
  EXPECT_NE(check_error("request_t", inside).find("request_t.text contains a NUL byte at character 5"), std::string::npos);
  Bytes unterminated = good;
  unterminated.back() = 'y';
  EXPECT_NE(check_error("request_t", unterminated).find("request_t.text is not NUL-terminated"), std::string::npos);
  tunesim::request_t out;
  EXPECT_TRUE(decode_message(good.data(), good.size(), out));
  EXPECT_EQ(out.text, r.text);
}

TEST(CheckedDecode, SchemaLimitsFromTheCommentsAreEnforced) {
  // input_t.event_count is "[0, 16]"; client_id is "1..64 chars".
  tunesim::input_t in{};
  in.client_id = "c";
  in.events.assign(17, 1);
  in.event_count = 17;
  tunesim::input_t out;
  std::string err;
  EXPECT_FALSE(dec(encode_message(in), out, &err));
  in.events.assign(16, 1);
  in.event_count = 16;
  EXPECT_TRUE(dec(encode_message(in), out, &err)) << err;
  EXPECT_EQ(out.events.size(), 16u);
  in.client_id.assign(65, 'x');
  EXPECT_FALSE(dec(encode_message(in), out, &err));
  EXPECT_NE(err.find("input_t.client_id length = 65 characters out of range [0, 64]"), std::string::npos) << err;
  // events_t.count is "[0, 1024]", status_t.reason_count "at most 64".
  tunesim::events_t ev{};
  ev.events.resize(1025);
  ev.count = 1025;
  tunesim::events_t ev_out;
  EXPECT_FALSE(dec(encode_message(ev), ev_out, &err));
  EXPECT_NE(err.find("events_t.count = 1025 out of range [0, 1024]"), std::string::npos) << err;
  tunesim::status_t st{};
  st.reasons.assign(65, "r");
  st.reason_counts.assign(65, 1);
  st.reason_count = 65;
  tunesim::status_t st_out;
  EXPECT_FALSE(dec(encode_message(st), st_out, &err));
  st.reasons.resize(64);
  st.reason_counts.resize(64);
  st.reason_count = 64;
  EXPECT_TRUE(dec(encode_message(st), st_out, &err)) << err;
}

TEST(CheckedDecode, ArrayCountsAreCheckedBeforeTheGeneratedDecoderAllocates) {
  // frame_t.size "[0, 1920*1080*4]": 8294400 is allowed by the schema but must fit the bytes.
  tunesim::frame_t f{};
  f.data = {1, 2, 3};
  f.size = 3;
  Bytes b = encode_message(f);
  const size_t size_at = b.size() - 3 - 4;
  for (uint32_t v : {8294400u, 4u}) {  // within the limit, more than the bytes
    Bytes x = b;
    put_be32(x, size_at, v);
    EXPECT_NE(check_error("frame_t", x).find("frame_t.data size = " + std::to_string(v) + " cannot fit in the 3 bytes"),
              std::string::npos) << v;
  }
  for (uint32_t v : {8294401u, 0xffffffffu}) {  // beyond the limit, or negative
    Bytes x = b;
    put_be32(x, size_at, v);
    EXPECT_NE(check_error("frame_t", x).find("out of range [0, 8294400]"), std::string::npos) << v;
  }
  // events_t elements are at least 24 bytes each (kind 2, name 4+1, wheel 4, value 8, text 4+1).
  tunesim::events_t ev{};
  ev.events.resize(2);
  ev.count = 2;
  Bytes e = encode_message(ev);
  put_be32(e, 8 + 8 + 8, 1000);  // more elements than bytes left
  EXPECT_NE(check_error("events_t", e).find("events_t.events size = 1000 cannot fit in the 48 bytes"), std::string::npos);
  put_be32(e, 8 + 8 + 8, 10);  // 10 bytes-sized, but not 10 events of 24 bytes
  EXPECT_NE(check_error("events_t", e).find("10 elements of at least 24 bytes cannot fit in the 48"), std::string::npos);
}

TEST(CheckedDecode, EveryTruncationOfAStateIsRejectedAndTheWholeOneDecodes) {
  tunesim::state_t s{};
  s.tick = 77;
  s.wheels[3].spin_rad_per_s = 4.5;
  const Bytes b = encode_message(s);
  tunesim::state_t out;
  for (size_t n = 0; n < b.size(); ++n) ASSERT_FALSE(decode_message(b.data(), n, out)) << n;
  ASSERT_TRUE(decode_message(b.data(), b.size(), out));
  EXPECT_EQ(out.tick, 77);
  EXPECT_EQ(out.wheels[3].spin_rad_per_s, 4.5);
}

TEST(CheckedDecode, WrongFingerprintNamesBothTypes) {
  const Bytes b = encode_message(tunesim::state_t{});
  tunesim::input_t out;
  std::string err;
  EXPECT_FALSE(decode_message(b.data(), b.size(), out, &err));
  EXPECT_NE(err.find("is not tunesim.input_t's"), std::string::npos) << err;
}

}  // namespace
}  // namespace tunesim::transport
