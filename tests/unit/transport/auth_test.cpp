// Message authentication (transport/auth.hpp): key files (created user-only, refused when
// others may read them or they are not regular files), HMAC-SHA256 tags (any changed byte or
// another key fails; the RFC 4231 test vector pins the primitive), the trailer being the last
// 40 bytes of every tagged message, the replay window, and SigningBus over a real LcmBus.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <openssl/hmac.h>

#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <fstream>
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
#include "sim_server/transport/lcm_bus.hpp"
#include "sim_server/transport/lcm_codec.hpp"
#include "sim_server/transport/lcm_source_filter.hpp"
#include "sim_server/transport/signing_bus.hpp"

namespace tunesim::transport {
namespace {

class TempDir {
 public:
  TempDir() {
    char t[] = "/tmp/tunesim-auth-unit-XXXXXX";
    path_ = mkdtemp(t);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

AuthKey key_of(uint8_t v) {
  AuthKey k;
  k.bytes.fill(v);
  return k;
}

std::vector<uint8_t> sample_input() {
  tunesim::input_t in{};
  in.client_id = "unit";
  in.seq = 7;
  in.value_mask = 1;
  in.throttle = 0.5;
  return encode_message(in);
}

TEST(KeyFile, CreatedUserOnlyThenReadBack) {
  TempDir d;
  const std::string path = d.path() + "/config/tunesim/key";
  bool created = false;
  auto k1 = load_key_file(path, true, &created);
  ASSERT_TRUE(k1.ok()) << k1.error().message;
  EXPECT_TRUE(created);
  struct stat st {};
  ASSERT_EQ(stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  ASSERT_EQ(stat((d.path() + "/config/tunesim").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0700u);
  auto k2 = load_key_file(path, true, &created);
  ASSERT_TRUE(k2.ok()) << k2.error().message;
  EXPECT_FALSE(created);
  EXPECT_EQ(k1->bytes, k2->bytes);
  // 32 random bytes: an all-zero or constant key would mean RAND_bytes was not used.
  int distinct = 0;
  for (size_t i = 1; i < k1->bytes.size(); ++i) distinct += k1->bytes[i] != k1->bytes[0];
  EXPECT_GT(distinct, 0);
  TempDir other;
  auto k3 = load_key_file(other.path() + "/key", true);
  ASSERT_TRUE(k3.ok()) << k3.error().message;
  EXPECT_NE(k1->bytes, k3->bytes);
}

TEST(KeyFile, RefusesWhatOthersMayReadOrWhatIsNotAFile) {
  TempDir d;
  const std::string path = d.path() + "/key";
  // Why the file is refused; empty when it is read.
  auto refusal = [](const std::string& p) {
    auto key = load_key_file(p, false);
    return key ? std::string() : key.error().message;
  };
  std::string err;
  ASSERT_TRUE(load_key_file(path, true).ok());
  ASSERT_EQ(chmod(path.c_str(), 0640), 0);
  EXPECT_FALSE((err = refusal(path)).empty());
  EXPECT_NE(err.find("mode 0640"), std::string::npos) << err;
  EXPECT_NE(err.find("chmod 600"), std::string::npos) << err;
  EXPECT_EQ(load_key_file(path, false).error().field, "key_file");
  EXPECT_EQ(load_key_file(path, false).error().value, path);
  ASSERT_EQ(chmod(path.c_str(), 0604), 0);
  EXPECT_FALSE((err = refusal(path)).empty());
  ASSERT_EQ(chmod(path.c_str(), 0600), 0);

  EXPECT_FALSE((err = refusal(d.path())).empty());  // a directory
  EXPECT_NE(err.find("not a regular file"), std::string::npos) << err;
  const std::string link = d.path() + "/link";
  ASSERT_EQ(symlink(path.c_str(), link.c_str()), 0);
  EXPECT_FALSE((err = refusal(link)).empty());
  EXPECT_NE(err.find("symbolic link"), std::string::npos) << err;
  const std::string fifo = d.path() + "/fifo";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_FALSE((err = refusal(fifo)).empty());  // O_NONBLOCK: refused, never blocks
  EXPECT_NE(err.find("not a regular file"), std::string::npos) << err;

  EXPECT_FALSE((err = refusal(d.path() + "/missing")).empty());
  EXPECT_NE(err.find("no key file at"), std::string::npos) << err;
  EXPECT_NE(err.find("--key-file"), std::string::npos) << err;

  const std::string junk = d.path() + "/junk";
  { std::ofstream(junk) << "not hex\n"; }
  chmod(junk.c_str(), 0600);
  EXPECT_FALSE((err = refusal(junk)).empty());
  EXPECT_NE(err.find("64 hex digits"), std::string::npos) << err;
}

TEST(KeyFile, DefaultPathFollowsXdgThenHome) {
  const char* old_xdg = std::getenv("XDG_CONFIG_HOME");
  const char* old_home = std::getenv("HOME");
  const std::string saved_xdg = old_xdg ? old_xdg : "", saved_home = old_home ? old_home : "";
  setenv("XDG_CONFIG_HOME", "/x/conf", 1);
  setenv("HOME", "/h/user", 1);
  EXPECT_EQ(default_key_path(), "/x/conf/tunesim/key");
  unsetenv("XDG_CONFIG_HOME");
  EXPECT_EQ(default_key_path(), "/h/user/.config/tunesim/key");
  setenv("XDG_CONFIG_HOME", "relative", 1);  // the spec says relative values are ignored
  EXPECT_EQ(default_key_path(), "/h/user/.config/tunesim/key");
  if (old_xdg) setenv("XDG_CONFIG_HOME", saved_xdg.c_str(), 1); else unsetenv("XDG_CONFIG_HOME");
  if (old_home) setenv("HOME", saved_home.c_str(), 1); else unsetenv("HOME");
}

TEST(MessageAuth, TagIsHmacSha256OfTheBytesWithTheTagZeroed) {
  // RFC 4231 test case 2 pins what OpenSSL computes for us: HMAC-SHA256("Jefe", "what do ya want for nothing?").
  const std::string key = "Jefe", data = "what do ya want for nothing?";
  unsigned char out[32];
  unsigned int len = 0;
  HMAC(EVP_sha256(), key.data(), static_cast<int>(key.size()), reinterpret_cast<const unsigned char*>(data.data()),
       data.size(), out, &len);
  ASSERT_EQ(len, 32u);
  EXPECT_EQ(out[0], 0x5b);
  EXPECT_EQ(out[1], 0xdc);
  EXPECT_EQ(out[31], 0x43);

  // Our tag equals that primitive over the message with its last 32 bytes zeroed.
  const AuthKey k = key_of(3);
  std::vector<uint8_t> bytes = sample_input();
  MessageAuth auth(k);
  ASSERT_TRUE(auth.sign(bytes.data(), bytes.size(), 1234567));
  std::vector<uint8_t> zeroed = bytes;
  std::fill(zeroed.end() - 32, zeroed.end(), 0);
  HMAC(EVP_sha256(), k.bytes.data(), 32, zeroed.data(), zeroed.size(), out, &len);
  EXPECT_TRUE(std::equal(out, out + 32, bytes.end() - 32));

  int64_t counter = 0;
  EXPECT_EQ(auth.verify(bytes.data(), bytes.size(), &counter), AuthCheck::Ok);
  EXPECT_EQ(counter, 1234567);
  tunesim::input_t decoded;
  ASSERT_TRUE(decode_message(bytes.data(), bytes.size(), decoded));  // still one valid input_t
  EXPECT_EQ(decoded.auth_counter, 1234567);
}

TEST(MessageAuth, AnyChangedByteAnotherKeyOrNoTagFails) {
  std::vector<uint8_t> bytes = sample_input();
  MessageAuth auth(key_of(9));
  EXPECT_EQ(auth.verify(bytes.data(), bytes.size()), AuthCheck::MissingTag);  // encoded, never signed
  ASSERT_TRUE(auth.sign(bytes.data(), bytes.size(), 42));
  for (size_t i = 0; i < bytes.size(); ++i) {
    std::vector<uint8_t> b = bytes;
    b[i] ^= 0x80;
    EXPECT_NE(auth.verify(b.data(), b.size()), AuthCheck::Ok) << "byte " << i;
  }
  EXPECT_EQ(MessageAuth(key_of(10)).verify(bytes.data(), bytes.size()), AuthCheck::BadTag);
  EXPECT_EQ(auth.verify(bytes.data(), 20), AuthCheck::MissingTag);  // too short for a trailer
  EXPECT_FALSE(auth.sign(bytes.data(), 20, 1));
}

// The byte-level signer relies on auth_counter + auth_tag being the last fields of every
// message: a field added after them would make signing overwrite it. Caught here.
template <class T>
void expect_trailer_last(const char* name) {
  T msg{};
  msg.auth_counter = 0x0102030405060708LL;
  for (int i = 0; i < 32; ++i) msg.auth_tag[i] = static_cast<int8_t>(0xA0 + i);
  const std::vector<uint8_t> b = encode_message(msg);
  ASSERT_GE(b.size(), 48u) << name;
  for (int i = 0; i < 32; ++i) EXPECT_EQ(b[b.size() - 32 + i], static_cast<uint8_t>(0xA0 + i)) << name;
  for (int i = 0; i < 8; ++i) EXPECT_EQ(b[b.size() - 40 + i], i + 1) << name;
}

TEST(MessageAuth, EveryMessageEndsWithCounterThenTag) {
  expect_trailer_last<tunesim::input_t>("input_t");
  expect_trailer_last<tunesim::request_t>("request_t");
  expect_trailer_last<tunesim::frame_request_t>("frame_request_t");
  expect_trailer_last<tunesim::reply_t>("reply_t");
  expect_trailer_last<tunesim::input_ack_t>("input_ack_t");
  expect_trailer_last<tunesim::state_t>("state_t");
  expect_trailer_last<tunesim::status_t>("status_t");
  expect_trailer_last<tunesim::tuning_t>("tuning_t");
  expect_trailer_last<tunesim::events_t>("events_t");
  expect_trailer_last<tunesim::frame_t>("frame_t");
}

TEST(ReplayWindow, AcceptsOnlyIncreasingCountersNearNow) {
  ReplayWindow w(30'000'000'000LL, 3);
  const int64_t now = 1'800'000'000'000'000'000LL;
  EXPECT_EQ(w.accept("a", now, now), AuthCheck::Ok);
  EXPECT_EQ(w.accept("a", now, now), AuthCheck::Replayed);
  EXPECT_EQ(w.accept("a", now - 1, now), AuthCheck::Replayed);
  EXPECT_EQ(w.accept("a", now + 1, now), AuthCheck::Ok);
  EXPECT_EQ(w.accept("b", now - 1, now), AuthCheck::Ok);  // per sender
  EXPECT_EQ(w.accept("c", now - 31'000'000'000LL, now), AuthCheck::OutOfWindow);
  EXPECT_EQ(w.accept("c", now + 31'000'000'000LL, now), AuthCheck::OutOfWindow);
  EXPECT_EQ(w.accept("c", INT64_MIN, now), AuthCheck::OutOfWindow);
  EXPECT_EQ(w.accept("c", INT64_MAX, now), AuthCheck::OutOfWindow);
  // Bounded: senders whose last counter left the window are forgotten first.
  const int64_t later = now + 40'000'000'000LL;
  EXPECT_EQ(w.accept("c", later, later), AuthCheck::Ok);
  EXPECT_EQ(w.accept("d", later, later), AuthCheck::Ok);
  EXPECT_LE(w.size(), 3u);
  EXPECT_EQ(w.accept("c", later, later), AuthCheck::Replayed);  // recent entries are kept
}

// A restarted receiver has forgotten every last counter; its start time refuses what was
// stamped before it, even a counter that is new to this window and inside ±30 s.
TEST(ReplayWindow, RefusesCountersStampedBeforeItsStart) {
  ReplayWindow w;
  const int64_t start = 1'800'000'000'000'000'000LL;
  w.set_start_ns(start);
  const int64_t now = start + 2'000'000'000LL;  // 2 s after the start
  EXPECT_EQ(w.accept("a", start - 1'000'000'000LL, now), AuthCheck::BeforeStart);  // 1 s before it
  EXPECT_EQ(w.accept("a", start, now), AuthCheck::BeforeStart);
  EXPECT_EQ(w.accept("a", start + 1, now), AuthCheck::Ok);  // nothing recorded by the refusals
  EXPECT_EQ(w.accept("b", start - 20'000'000'000LL, now), AuthCheck::BeforeStart);
  EXPECT_EQ(w.accept("b", now - 1, now), AuthCheck::Ok);
  EXPECT_STREQ(auth_reason(AuthCheck::BeforeStart), "auth.before_start");
}

TEST(AuthCounter, StrictlyIncreasingFromTheRealtimeClock) {
  AuthCounter c;
  const int64_t t0 = realtime_ns();
  int64_t last = c.next();
  EXPECT_GE(last, t0);
  for (int i = 0; i < 10000; ++i) {
    const int64_t v = c.next();
    ASSERT_GT(v, last);
    last = v;
  }
  EXPECT_LT(last - realtime_ns(), 1'000'000'000LL);
}

// LCM's in-process provider (memq://): what the signing bus publishes is dispatched by the same
// LCM instance to its own subscription, bytes as sent, with no socket involved.
TEST(SigningBus, PublishedBytesVerifyWithFreshCountersOverRealLcm) {
  auto inner = LcmBus::open("memq://");
  ASSERT_TRUE(inner) << inner.error().message;
  SigningBus sender(std::move(*inner), key_of(5), true);
  std::mutex m;
  std::condition_variable cv;
  std::vector<std::vector<uint8_t>> got;
  sender.subscribe("AUTH_UNIT", [&](const ReceivedMessage& msg) {  // the inner bus's raw bytes
    std::lock_guard<std::mutex> lock(m);
    got.emplace_back(msg.data, msg.data + msg.size);
    cv.notify_all();
  });
  ASSERT_EQ(sender.start().message(), "");
  const std::vector<uint8_t> bytes = sample_input();
  for (int i = 0; i < 2; ++i) ASSERT_EQ(sender.publish("AUTH_UNIT", bytes.data(), bytes.size()).message(), "");
  std::unique_lock<std::mutex> lock(m);
  ASSERT_TRUE(cv.wait_for(lock, std::chrono::seconds(3), [&] { return got.size() >= 2; }));
  MessageAuth auth(key_of(5));
  int64_t c0 = 0, c1 = 0;
  EXPECT_EQ(auth.verify(got[0].data(), got[0].size(), &c0), AuthCheck::Ok);
  EXPECT_EQ(auth.verify(got[1].data(), got[1].size(), &c1), AuthCheck::Ok);
  EXPECT_GT(c1, c0);  // a resend of the same bytes gets a new counter
  EXPECT_EQ(auth.verify(bytes.data(), bytes.size()), AuthCheck::MissingTag);  // caller's copy untouched
  lock.unlock();
  sender.stop();
}

TEST(LcmSourceFilter, UrlsAndAddresses) {
  EXPECT_EQ(udpm_url_port("udpm://239.255.76.67:7667?ttl=0"), 7667);
  EXPECT_EQ(udpm_url_port("udpm://239.255.76.67:7701"), 7701);
  EXPECT_EQ(udpm_url_port("udpm://239.255.76.67"), 7667);
  EXPECT_EQ(udpm_url_port("udpm://239.255.76.67:x"), -1);
  EXPECT_EQ(udpm_url_port("memq://"), -1);
  EXPECT_FALSE(udpm_url_leaves_host("udpm://239.255.76.67:7667?ttl=0"));
  EXPECT_FALSE(udpm_url_leaves_host("udpm://239.255.76.67:7667"));
  EXPECT_TRUE(udpm_url_leaves_host("udpm://239.255.76.67:7667?recv_buf_size=100&ttl=1"));
  for (uint32_t a : local_ipv4_addresses()) EXPECT_NE(a >> 24, 127u);
}

}  // namespace
}  // namespace tunesim::transport
