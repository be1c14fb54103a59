// Hostile bytes against the real daemon: the 80-byte REQUEST whose text length is 0x80000000
// (it crashed the generated decoder), every input the fuzzers kept (tests/fuzz/corpus/), and
// truncated and length-corrupted encodings of every message type, on every channel. They are
// sent unsigned and exactly as built (a signing bus would rewrite their last 40 bytes). The
// daemon decodes before it authenticates, so it stays up and ticks on; STATUS counts exactly
// the messages the checked decoder rejects, per channel (malformed.<CHANNEL>), none under
// auth.*, and the state is byte for byte what it was.
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>

#include "server_fixture.hpp"
#include "sim_server/transport/bus_factory.hpp"
#include "tests/support/lcm_layout.hpp"

namespace tunesim::testing {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<uint8_t>;

constexpr std::string_view kInbound[] = {channels::kInput, channels::kRequest, channels::kFrameRequest};
constexpr std::string_view kOutbound[] = {channels::kState,    channels::kStatus, channels::kEvents, channels::kInputAck,
                                          channels::kReply,    channels::kTuning, channels::kFrame};

// Whether the daemon's decoder for the channel accepts the bytes (the same checked path).
bool decodes_on(std::string_view channel, const Bytes& b) {
  if (channel == channels::kInput) {
    tunesim::input_t m;
    return transport::decode_message(b.data(), b.size(), m).ok();
  }
  if (channel == channels::kRequest) {
    tunesim::request_t m;
    return transport::decode_message(b.data(), b.size(), m).ok();
  }
  tunesim::frame_request_t m;
  return transport::decode_message(b.data(), b.size(), m).ok();
}

// The REQUEST of the report, from the current encoding: client_id "attack1", and the bytes end
// right after a text length field of 0x80000000 (80 bytes). whole: the same field in an
// otherwise complete message (overwrite and the authentication trailer after it), text's NUL cut.
Bytes crash_request(bool whole) {
  tunesim::request_t r{};
  r.client_id = "attack1";
  r.kind = tunesim::request_t::SAVE;
  Bytes b = transport::encode_message(r);
  const size_t text_at = lcm_member_offset("request_t", "text", b).value_or(0);
  EXPECT_GT(text_at, 0u);
  if (whole)
    b.erase(b.begin() + static_cast<long>(text_at + 4));  // the empty text's NUL
  else
    b.resize(text_at + 4);
  b[text_at] = 0x80;
  b[text_at + 1] = b[text_at + 2] = b[text_at + 3] = 0;
  return b;
}

// Valid encodings of every type, with non-empty strings and arrays (each length field present).
std::vector<Bytes> valid_messages() {
  std::vector<Bytes> out;
  tunesim::input_t in{};
  in.client_id = "hostile";
  in.seq = 5;
  in.events = {1, 2};
  in.event_count = 2;
  out.push_back(transport::encode_message(in));
  tunesim::request_t rq{};
  rq.client_id = "hostile";
  rq.kind = tunesim::request_t::SET_TUNING_VALUES;
  rq.text = "suspension.damping_factor=0.7";
  out.push_back(transport::encode_message(rq));
  tunesim::frame_request_t fr{};
  fr.client_id = "hostile";
  fr.width = fr.height = 32;
  out.push_back(transport::encode_message(fr));
  out.push_back(transport::encode_message(tunesim::state_t{}));
  tunesim::status_t st{};
  st.reasons = {"x"};
  st.reason_counts = {1};
  st.reason_count = 1;
  st.client_ids = {"y"};
  st.client_count = 1;
  out.push_back(transport::encode_message(st));
  tunesim::events_t ev{};
  ev.events.resize(1);
  ev.count = 1;
  out.push_back(transport::encode_message(ev));
  out.push_back(transport::encode_message(tunesim::input_ack_t{}));
  out.push_back(transport::encode_message(tunesim::reply_t{}));
  out.push_back(transport::encode_message(tunesim::tuning_t{}));
  tunesim::frame_t f{};
  f.data = {1, 2, 3};
  f.size = 3;
  out.push_back(transport::encode_message(f));
  return out;
}

// Truncations and 32-bit length fields set to hostile values at every offset.
std::vector<Bytes> damaged(const Bytes& good) {
  std::vector<Bytes> out;
  for (size_t n : {size_t(0), size_t(1), size_t(7), size_t(8), size_t(12), good.size() / 2, good.size() - 1})
    if (n < good.size()) out.emplace_back(good.begin(), good.begin() + static_cast<long>(n));
  const size_t last = std::min<size_t>(good.size() - 4, 160);
  for (size_t at = 8; at <= last; ++at)
    for (uint32_t v : {0x80000000u, 0xffffffffu, 0x7fffffffu, 0u, 0x00010000u}) {
      Bytes b = good;
      for (int k = 0; k < 4; ++k) b[at + static_cast<size_t>(k)] = static_cast<uint8_t>(v >> (24 - 8 * k));
      out.push_back(std::move(b));
    }
  Bytes trailing = good;
  trailing.push_back(0);
  out.push_back(std::move(trailing));
  return out;
}

// Every input kept under tests/fuzz/corpus/ (crash regressions and seeds).
std::vector<Bytes> kept_fuzz_inputs() {
  std::vector<Bytes> out;
  const fs::path root = fs::path(TUNESIM_SOURCE_DIR) / "tests/fuzz/corpus";
  if (!fs::exists(root)) return out;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (!e.is_regular_file() || e.path().filename().string().rfind("README", 0) == 0) continue;
    std::ifstream f(e.path(), std::ios::binary);
    out.emplace_back((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  }
  return out;
}

int64_t reason(const tunesim::status_t& s, const std::string& name) {
  for (int32_t i = 0; i < s.reason_count; ++i)
    if (s.reasons[static_cast<size_t>(i)] == name) return s.reason_counts[static_cast<size_t>(i)];
  return 0;
}

class MalformedTest : public ServerTest {
 protected:
  void TearDown() override {
    if (raw_) raw_->stop();
    raw_.reset();
    ServerTest::TearDown();
  }
  // A bus that publishes bytes as they are: the client's bus signs, i.e. rewrites the last 40
  // bytes of everything it sends (and would turn a damaged trailer into a valid one).
  bool OpenRawBus() {
    transport::TransportOptions o = ep_.options();
    o.sign_key.reset();
    auto made = transport::make_bus(o);
    if (auto* e = made.if_error()) {
      ADD_FAILURE() << e->message;
      return false;
    }
    raw_ = std::move(*made);
    const std::string err = raw_->start().message();
    EXPECT_EQ(err, "");
    return err.empty();
  }
  // Until the raw bus's messages reach the daemon (DDS matches a new participant after a
  // while): a 1-byte message on each inbound channel until each channel counts one more
  // malformed; then a pause so that none of them is still in flight.
  bool RawBusReachesDaemon() {
    const auto st = c().status();
    if (!st) return false;
    const auto deadline = Clock::now() + 10s;
    const Bytes probe = {0};
    while (Clock::now() < deadline) {
      for (std::string_view ch : kInbound) (void)raw_->publish(c().channel(ch), probe.data(), probe.size());
      std::this_thread::sleep_for(200ms);
      const auto now = c().status();
      bool all = now.has_value();
      for (std::string_view ch : kInbound)
        all = all && reason(*now, "malformed." + std::string(ch)) > reason(*st, "malformed." + std::string(ch));
      if (all) {
        std::this_thread::sleep_for(500ms);
        return true;
      }
    }
    return false;
  }
  // Publishes in bursts so the loopback receive buffer never overflows: unsigned once the raw
  // bus is open, else signed by the client's bus (well-formed messages then pass the tag check).
  void Send(std::string_view name, const Bytes& b) {
    transport::Bus& bus = raw_ ? *raw_ : c().bus();
    (void)bus.publish(c().channel(name), b.data(), b.size());
    if (++sent_ % 50 == 0) std::this_thread::sleep_for(3ms);
  }
  // The next STATUS whose malformed counts reach want (they only grow); nullopt after timeout.
  std::optional<tunesim::status_t> StatusReaching(const std::map<std::string, int64_t>& want) {
    const auto deadline = Clock::now() + 15s;
    std::optional<tunesim::status_t> last;
    while (Clock::now() < deadline) {
      const size_t n = c().count(c().statuses_);
      last = c().wait_for<tunesim::status_t>(c().statuses_, [](const tunesim::status_t&) { return true; }, 2500ms, n);
      if (!last) continue;
      bool all = true;
      for (const auto& [ch, v] : want) all = all && reason(*last, "malformed." + ch) >= v;
      if (all) return last;
    }
    return last;
  }
  // The state the daemon publishes on PAUSE (re-published while paused), encoded, with the
  // authentication trailer zeroed: its counter and tag are new on every publication.
  Bytes PausedState() {
    const size_t n = c().count(c().states_);
    const tunesim::reply_t rep = Simple(tunesim::request_t::PAUSE);
    EXPECT_TRUE(rep.ok) << rep.error;
    auto s = c().wait_for<tunesim::state_t>(
        c().states_, [&](const tunesim::state_t& x) { return x.tick == rep.tick; }, 3000ms, n);
    EXPECT_TRUE(s.has_value()) << "no STATE after PAUSE";
    if (!s) return {};
    s->auth_counter = 0;
    std::fill(std::begin(s->auth_tag), std::end(s->auth_tag), int8_t{0});
    return transport::encode_message(*s);
  }
  size_t sent_ = 0;
  std::unique_ptr<transport::Bus> raw_;
};

TEST_P(MalformedTest, HostileBytesAreCountedPerChannelAndChangeNothing) {
  Start(24);
  const Bytes crash = crash_request(false);
  EXPECT_EQ(crash.size(), 80u) << "the fields before request_t.text are no longer those of the report";
  const Bytes crash_whole = crash_request(true);
  for (const Bytes* b : {&crash, &crash_whole}) {
    tunesim::request_t m;
    const auto decoded_r = transport::decode_message(b->data(), b->size(), m);
    ASSERT_FALSE(decoded_r.ok());
    const std::string err = decoded_r.message();
    EXPECT_NE(err.find("request_t.text length = -2147483648"), std::string::npos) << err;
  }
  ASSERT_TRUE(OpenRawBus());
  ASSERT_TRUE(RawBusReachesDaemon()) << "unsigned bytes never reached the daemon";

  const Bytes before = PausedState();
  const auto st0 = c().status();
  ASSERT_TRUE(st0.has_value());

  // Everything the daemon's decoder rejects, on each of its channels, and the same bytes on
  // the channels it only publishes (which it must not read).
  std::vector<Bytes> hostile = {crash, crash_whole};
  for (const Bytes& good : valid_messages())
    for (Bytes& b : damaged(good)) hostile.push_back(std::move(b));
  for (Bytes& b : kept_fuzz_inputs()) hostile.push_back(std::move(b));
  std::map<std::string, int64_t> want;
  int64_t inbound_sent = 0;
  for (std::string_view name : kInbound) {
    const std::string ch(name);
    want[ch] = reason(*st0, "malformed." + ch);
    for (const Bytes& b : hostile)
      if (!decodes_on(ch, b)) {
        Send(ch, b);
        ++want[ch];
        ++inbound_sent;
      }
  }
  for (std::string_view ch : kOutbound)
    for (size_t i = 0; i < hostile.size(); i += 7) Send(ch, hostile[i]);

  auto st1 = StatusReaching(want);
  ASSERT_TRUE(st1.has_value());
  ASSERT_TRUE(server_->running()) << "the daemon died";
  for (const auto& [ch, v] : want) EXPECT_EQ(reason(*st1, "malformed." + ch), v) << ch;
  EXPECT_EQ(st1->malformed_messages - st0->malformed_messages, inbound_sent);
  // Malformed is counted before authentication: nothing of it reaches the tag check.
  EXPECT_EQ(st1->rejected_messages, st0->rejected_messages);
  for (const char* r : {"auth.missing_tag", "auth.bad_tag", "auth.replayed", "auth.out_of_window"})
    EXPECT_EQ(reason(*st1, r), reason(*st0, r)) << r;
  EXPECT_EQ(st1->inputs_applied, st0->inputs_applied);
  // The GET_STATUS requests of c().status() are the only other messages it received.
  EXPECT_GE(st1->messages_received - st0->messages_received, inbound_sent);
  EXPECT_LE(st1->messages_received - st0->messages_received, inbound_sent + 64);

  EXPECT_EQ(PausedState(), before) << "malformed messages changed the state";

  // It ticks on: a step advances exactly one tick, and playing advances the clock.
  const tunesim::reply_t step = Step(1);
  ASSERT_TRUE(step.ok) << step.error;
  const tunesim::reply_t play = Simple(tunesim::request_t::PLAY);
  ASSERT_TRUE(play.ok) << play.error;
  const auto later = c().wait_for<tunesim::state_t>(
      c().states_, [&](const tunesim::state_t& s) { return s.tick > play.tick + 100; }, 5000ms);
  EXPECT_TRUE(later.has_value()) << "no ticks after the hostile messages";
  EXPECT_TRUE(server_->running());
}

// The kept fuzz inputs that do decode (the harnesses also fuzz validation) are sent as they are:
// they are answered or rejected, never fatal.
TEST_P(MalformedTest, WellFormedFuzzInputsAreHandled) {
  Start(25);
  ASSERT_TRUE(Simple(tunesim::request_t::PAUSE).ok);
  size_t n = 0;
  for (const Bytes& b : kept_fuzz_inputs())
    for (std::string_view ch : kInbound)
      if (decodes_on(ch, b)) {
        tunesim::request_t r;
        if (ch == channels::kRequest && transport::decode_message(b.data(), b.size(), r) &&
            (r.kind == tunesim::request_t::SAVE || r.kind == tunesim::request_t::LOAD))
          continue;  // files are another test's subject
        Send(ch, b);
        ++n;
      }
  std::this_thread::sleep_for(500ms);
  EXPECT_TRUE(server_->running()) << "the daemon died after " << n << " well-formed fuzz inputs";
  EXPECT_TRUE(c().wait_ready(5000ms));
}

INSTANTIATE_TEST_SUITE_P(Transports, MalformedTest, ::testing::Values("lcm", "dds"), TransportName);

}  // namespace
}  // namespace tunesim::testing
