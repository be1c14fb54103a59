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
#include "tests/support/lcm_layout.hpp"

namespace tunesim::transport {
namespace {

using Bytes = std::vector<uint8_t>;

void put_be32(Bytes& b, size_t at, uint32_t v) {
  if (at + 4 > b.size()) {
    ADD_FAILURE() << "offset " << at << " is outside the " << b.size() << " bytes";
    return;
  }
  for (int k = 0; k < 4; ++k) b[at + static_cast<size_t>(k)] = static_cast<uint8_t>(v >> (24 - 8 * k));
}
template <class T>
bool dec(const Bytes& b, T& out, std::string* err) {
  const Result<void> r = decode_message(b.data(), b.size(), out);
  *err = r.message();
  return r.ok();
}
uint32_t get_be32(const Bytes& b, size_t at) {
  if (at + 4 > b.size()) return 0xdeadbeefu;
  return uint32_t(b[at]) << 24 | uint32_t(b[at + 1]) << 16 | uint32_t(b[at + 2]) << 8 | b[at + 3];
}
// Where a member's encoding starts in b, from the schema (tests/support/lcm_layout.hpp).
size_t offset_of(const char* type, const char* member, const Bytes& b) {
  const auto at = tunesim::testing::lcm_member_offset(type, member, b);
  if (!at) ADD_FAILURE() << "no offset for " << type << "." << member;
  return at.value_or(b.size());
}
std::string check_error(const char* type, const Bytes& b) {
  auto checked = msgs::tunesim_schema().check(type, b.data(), b.size());
  EXPECT_FALSE(checked);
  return checked ? std::string() : checked.error().message;
}

// The REQUEST of the crash report: client_id "attack1", and the message ends right after a text
// length field of 0x80000000 (80 bytes when the issue was filed: 72 + "attack1\0" - the text's
// NUL). Built from the current encoding, so it carries today's fingerprint and reaches the
// length check. The same field in an otherwise whole message (overwrite and the
// authentication trailer after it) is rejected the same way.
TEST(CheckedDecode, TheEightyByteRequestThatCrashedTheDaemonIsRejected) {
  tunesim::request_t r{};
  r.client_id = "attack1";
  const Bytes good = encode_message(r);
  const size_t text_at = offset_of("request_t", "text", good);
  ASSERT_EQ(get_be32(good, text_at), 1u) << "the empty text is its NUL alone";

  Bytes crash(good.begin(), good.begin() + static_cast<long>(text_at + 4));
  put_be32(crash, text_at, 0x80000000u);
  EXPECT_EQ(crash.size(), 80u) << "the fields before text are no longer those of the report";
  Bytes whole = good;
  whole.erase(whole.begin() + static_cast<long>(text_at + 4));  // the NUL, as in the report
  put_be32(whole, text_at, 0x80000000u);
  for (const Bytes* b : {&crash, &whole}) {
    tunesim::request_t out;
    const auto decoded_r = decode_message(b->data(), b->size(), out);
    EXPECT_FALSE(decoded_r.ok()) << b->size();
    const std::string err = decoded_r.message();
    EXPECT_NE(err.find("request_t.text length = -2147483648"), std::string::npos) << err;
  }
}

TEST(CheckedDecode, StringLengthsOutOfRangeAreRejected) {
  tunesim::request_t r{};
  r.client_id = "abc";
  r.text = "hello";
  const Bytes good = encode_message(r);
  const size_t text_at = offset_of("request_t", "text", good);
  ASSERT_EQ(get_be32(good, text_at), 6u);  // "hello" and its NUL
  const uint32_t left = static_cast<uint32_t>(good.size() - text_at - 4);
  for (uint32_t v : {0u, 0xffffffffu, left + 1, 0x7fffffffu}) {  // NUL missing, negative, too long
    Bytes b = good;
    put_be32(b, text_at, v);
    const std::string err = check_error("request_t", b);
    EXPECT_NE(err.find("request_t.text length"), std::string::npos) << v << ": " << err;
  }
  Bytes b = good;
  put_be32(b, offset_of("request_t", "client_id", good), 0x40000000u);  // client_id claims 1 GiB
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
  const size_t text_chars = offset_of("request_t", "text", good) + 4;
  Bytes inside = good;
  inside[text_chars + 5] = 0;
  EXPECT_NE(check_error("request_t", inside).find("request_t.text contains a NUL byte at character 5"), std::string::npos);
  Bytes unterminated = good;
  unterminated[text_chars + r.text.size()] = 'y';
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
  const size_t size_at = offset_of("frame_t", "size", b);
  ASSERT_EQ(get_be32(b, size_at), 3u);
  const size_t left = b.size() - size_at - 4;  // the data and what follows it
  for (uint32_t v : {8294400u, static_cast<uint32_t>(left + 1)}) {  // within the limit, more than the bytes
    Bytes x = b;
    put_be32(x, size_at, v);
    EXPECT_NE(check_error("frame_t", x).find("frame_t.data size = " + std::to_string(v) + " cannot fit in the " +
                                             std::to_string(left) + " bytes"),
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
  const size_t count_at = offset_of("events_t", "count", e);
  ASSERT_EQ(get_be32(e, count_at), 2u);
  const size_t events_left = e.size() - count_at - 4;  // 2 events of 24 bytes and what follows them
  ASSERT_GE(events_left, 48u);
  ASSERT_LT(events_left, 10u * 24);
  const std::string left_s = std::to_string(events_left);
  put_be32(e, count_at, static_cast<uint32_t>(events_left + 1));  // more elements than bytes left
  EXPECT_NE(check_error("events_t", e).find("events_t.events size = " + std::to_string(events_left + 1) + " cannot fit in the " +
                                            left_s + " bytes"),
            std::string::npos);
  put_be32(e, count_at, 10);  // 10 bytes-sized, but not 10 events of 24 bytes
  EXPECT_NE(check_error("events_t", e).find("10 elements of at least 24 bytes cannot fit in the " + left_s), std::string::npos);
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
  const auto decoded_r = decode_message(b.data(), b.size(), out);
  EXPECT_FALSE(decoded_r.ok());
  const std::string err = decoded_r.message();
  EXPECT_NE(err.find("is not tunesim.input_t's"), std::string::npos) << err;
}

}  // namespace
}  // namespace tunesim::transport
