// The CLI Client's input acknowledgement when the first ack is late: the Client resends the
// input, the daemon refuses the resend as a repeat (intake.cpp) before the original ack comes.
// The original decides: "not applied" during a replay stays not applied, an applied input keeps
// its tick, and without the original the Client says it does not know; it never reports ok
// without an applied tick. A scripted responder on the Client's own bus (LCM's in-process
// memq:// provider, signed with the test key) plays the daemon, so the order is exact.
#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <mutex>
#include <ostream>

#include "clients/cli/client.hpp"
#include "msgs/channels.hpp"
#include "sim_server/transport/lcm_codec.hpp"
#include "tests/support/test_key.hpp"
#include "tunesim/input_t.hpp"

namespace tunesim::cli {
namespace {

enum class Original { NotApplied, AppliedAt42, Lost, BeforeTheRepeat };

// The daemon's refusal of a seq it has seen (sim_server/app/intake.cpp).
tunesim::input_ack_t repeat_rejection(const tunesim::input_t& in) {
  tunesim::input_ack_t a{};
  a.client_id = in.client_id;
  a.seq = in.seq;
  a.ok = false;
  a.applied_tick = -1;
  a.error = "input_t.seq = " + std::to_string(in.seq) + " must be greater than the last seq " + std::to_string(in.seq) +
            " of client '" + in.client_id + "' (repeat or reordered)";
  return a;
}

tunesim::input_ack_t original_ack(const tunesim::input_t& in, bool applied) {
  tunesim::input_ack_t a{};
  a.client_id = in.client_id;
  a.seq = in.seq;
  a.ok = applied;
  a.applied_tick = applied ? 42 : -1;
  if (!applied) a.error = "not applied: the server is replaying recorded inputs, which override live inputs and retunes";
  return a;
}

class ClientAck : public ::testing::TestWithParam<Original> {
 protected:
  void SetUp() override {
    CommonOptions o;
    o.lcm_url = "memq://";
    o.client_id = "ack-test";
    o.key_file = tunesim::testing::test_key_file();
    o.retry_interval_s = 0.05;
    auto c = Client::connect(o);
    ASSERT_TRUE(c.ok()) << c.error().message;
    client_ = std::move(*c);
    const std::string ack_channel = client_->channel(channels::kInputAck);
    // Silent on the first copy; on the resend, the repeat refusal and the original in the order
    // of the case (both signed by the Client's bus, as the daemon's would be by its key).
    client_->bus().subscribe(client_->channel(channels::kInput), [this, ack_channel](const transport::ReceivedMessage& m) {
      tunesim::input_t in;
      if (!transport::decode_message(m, in) || ++copies_[in.seq] != 2) return;
      transport::Bus& bus = client_->bus();
      const Original how = GetParam();
      if (how == Original::BeforeTheRepeat) (void)transport::publish_message(bus, ack_channel, original_ack(in, true));
      (void)transport::publish_message(bus, ack_channel, repeat_rejection(in));
      if (how == Original::NotApplied) (void)transport::publish_message(bus, ack_channel, original_ack(in, false));
      if (how == Original::AppliedAt42) (void)transport::publish_message(bus, ack_channel, original_ack(in, true));
    });
  }
  std::map<int64_t, int> copies_;  // bus thread only
  std::unique_ptr<Client> client_;  // last: its bus stops before copies_ goes
};

TEST_P(ClientAck, TheOriginalAckDecidesNeverTheRepeatRefusal) {
  InputSpec in;
  in.throttle = 0.5;
  const Result<AckResult> ack = client_->send_input(in, true, 1.0);
  switch (GetParam()) {
    case Original::NotApplied:
      ASSERT_TRUE(ack) << ack.error().message;
      EXPECT_FALSE(ack->ok) << "a refused input was reported applied (applied_tick " << ack->applied_tick << ")";
      EXPECT_NE(ack->error.find("not applied"), std::string::npos) << ack->error;
      break;
    case Original::AppliedAt42:
    case Original::BeforeTheRepeat:
      ASSERT_TRUE(ack) << ack.error().message;
      EXPECT_TRUE(ack->ok) << ack->error;
      EXPECT_EQ(ack->applied_tick, 42);
      EXPECT_GE(ack->attempts, 2);
      break;
    case Original::Lost:
      ASSERT_FALSE(ack) << "ok = " << ack->ok << ", applied_tick " << ack->applied_tick;
      EXPECT_NE(ack.error().message.find("whether it was applied is unknown"), std::string::npos)
          << ack.error().message;
      break;
  }
}

const char* name_of(Original o) {
  static const char* const names[] = {"NotApplied", "AppliedAt42", "Lost", "BeforeTheRepeat"};
  return names[static_cast<int>(o)];
}
void PrintTo(Original o, std::ostream* os) { *os << name_of(o); }
std::string OrderName(const ::testing::TestParamInfo<Original>& p) { return name_of(p.param); }

INSTANTIATE_TEST_SUITE_P(Orders, ClientAck,
                         ::testing::Values(Original::NotApplied, Original::AppliedAt42, Original::Lost,
                                           Original::BeforeTheRepeat),
                         OrderName);

}  // namespace
}  // namespace tunesim::cli
