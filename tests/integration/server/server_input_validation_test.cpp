// Through the real daemon: bad inputs of each kind (malformed / truncated bytes, unknown enum
// values, NaN / Inf, out-of-range values, bad requests) are rejected with an error naming the
// field, counted in STATUS, and leave STATE unaffected. A retune changes the physics.
#include <nlohmann/json.hpp>

#include "server_fixture.hpp"

namespace tunesim::testing {
namespace {

using R = tunesim::request_t;

class BadInputTest : public ServerTest {};

TEST_P(BadInputTest, BadInputsAreRejectedNamingTheFieldAndStateIsUnaffected) {
  Start(5, {"--paused"});
  const double nan = std::nan("");
  const double inf = INFINITY;
  struct Case {
    std::function<void(tunesim::input_t&)> spoil;
    std::string field;
  };
  const std::vector<Case> cases = {
      {[](auto& in) { in.value_mask = tunesim::input_t::THROTTLE; in.throttle = 1.5; }, "input_t.throttle"},
      {[&](auto& in) { in.value_mask = tunesim::input_t::STEER; in.steer = nan; }, "input_t.steer"},
      {[&](auto& in) { in.value_mask = tunesim::input_t::BRAKE; in.brake = inf; }, "input_t.brake"},
      {[&](auto& in) { in.value_mask = tunesim::input_t::HANDBRAKE; in.handbrake = -0.1; }, "input_t.handbrake"},
      {[](auto& in) { in.value_mask = 0x30; }, "input_t.value_mask"},
      {[](auto& in) { in.events = {9}; in.event_count = 1; }, "input_t.events[0]"},
      {[](auto& in) { in.events = {1, 2, 0}; in.event_count = 3; }, "input_t.events[2]"},
  };
  for (const auto& k : cases) {
    auto in = c().make_input();
    in.value_mask = tunesim::input_t::THROTTLE;
    in.throttle = 0.2;
    k.spoil(in);
    c().send_input(in);
    auto ack = c().wait_ack(in.seq);
    ASSERT_TRUE(ack) << k.field;
    EXPECT_FALSE(ack->ok) << k.field;
    EXPECT_EQ(ack->applied_tick, -1);
    EXPECT_NE(ack->error.find(k.field), std::string::npos) << "error '" << ack->error << "' should name " << k.field;
  }
  // A repeated sequence number is rejected too.
  auto good = c().make_input();
  c().send_input(good);
  ASSERT_TRUE(c().wait_ack(good.seq));
  auto repeat = good;
  repeat.value_mask = tunesim::input_t::THROTTLE;
  repeat.throttle = 0.9;
  c().send_input(repeat);
  auto ack = c().wait_for<tunesim::input_ack_t>(
      c().acks_, [&](const auto& a) { return a.seq == good.seq && !a.ok; }, 2000ms);
  ASSERT_TRUE(ack);
  EXPECT_NE(ack->error.find("input_t.seq"), std::string::npos) << ack->error;

  // Malformed bytes: garbage, a truncated INPUT, an INPUT with a huge event count, an empty
  // message, and 17 events (beyond the schema's event_count [0, 16]: malformed, so never acked).
  auto bytes = transport::encode_message(c().make_input());
  auto seventeen = c().make_input();
  seventeen.events.assign(17, 2);
  seventeen.event_count = 17;
  const std::vector<std::vector<uint8_t>> junk = {
      {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13},
      std::vector<uint8_t>(bytes.begin(), bytes.begin() + static_cast<long>(bytes.size() / 2)),
      [&] {
        auto b = bytes;
        b[b.size() - 4 - transport::kAuthTrailerBytes] = 0x7f;  // event_count = 0x7f000000
        return b;
      }(),
      {},
      transport::encode_message(seventeen),
  };
  for (const auto& j : junk) (void)c().bus().publish(c().channel(channels::kInput), j.data(), j.size());
  for (const auto& j : junk) (void)c().bus().publish(c().channel(channels::kRequest), j.data(), j.size());
  for (const auto& j : junk) (void)c().bus().publish(c().channel(channels::kFrameRequest), j.data(), j.size());

  // Bad requests name the field.
  struct ReqCase {
    std::function<void(tunesim::request_t&)> spoil;
    std::string field;
  };
  const std::vector<ReqCase> reqs = {
      {[](auto& r) { r.kind = 99; }, "request_t.kind"},
      {[](auto& r) { r.kind = R::STEP; r.count = 0; }, "request_t.count"},
      {[](auto& r) { r.kind = R::STEP; r.count = -5; }, "request_t.count"},
      {[](auto& r) { r.kind = R::SET_RUN_MODE; r.mode = 7; }, "request_t.mode"},
      {[&](auto& r) { r.kind = R::SET_RUN_MODE; r.mode = R::MODE_FACTOR; r.factor = nan; }, "request_t.factor"},
      {[](auto& r) { r.kind = R::SET_RUN_MODE; r.mode = R::MODE_FACTOR; r.factor = 1000; }, "request_t.factor"},
      {[](auto& r) { r.kind = R::SET_TUNING_VALUES; r.text = "suspension.damping_factor=7"; }, "suspension.damping_factor"},
      {[](auto& r) { r.kind = R::SET_TUNING_VALUES; r.text = "suspension.no_such_key=1"; }, "suspension.no_such_key"},
      {[](auto& r) { r.kind = R::SET_TUNING; r.text = "[body]\ncar_mass_kg = -3\n"; }, "car_mass_kg"},
      {[](auto& r) { r.kind = R::SET_TUNING; r.text = "this is = = not toml"; }, "request_t.text"},
  };
  for (const auto& k : reqs) {
    auto r = c().make_request(R::GET_STATUS);
    k.spoil(r);
    auto rep = c().request(r);
    ASSERT_TRUE(rep) << k.field;
    EXPECT_FALSE(rep->ok) << k.field;
    EXPECT_NE(rep->error.find(k.field), std::string::npos) << "error '" << rep->error << "' should name " << k.field;
  }
  // Bad frame request: width out of range.
  tunesim::frame_request_t fr{};
  fr.client_id = c().client_id();
  fr.request_id = 1;
  fr.width = 5000;
  fr.height = 100;
  (void)transport::publish_message(c().bus(), c().channel(channels::kFrameRequest), fr);
  auto frame = c().wait_for<tunesim::frame_t>(c().frames_, [&](const auto& f) { return f.request_id == 1; }, 3000ms);
  ASSERT_TRUE(frame);
  EXPECT_FALSE(frame->ok);
  EXPECT_NE(frame->error.find("frame_request_t.width"), std::string::npos) << frame->error;

  // Still alive, still at tick 0, and the next tick uses none of the rejected values.
  auto step = Step(1);
  ASSERT_TRUE(step.ok);
  EXPECT_EQ(step.tick, 1);
  auto st = StateAt(1);
  ASSERT_TRUE(st);
  EXPECT_EQ(st->throttle, 0.0);
  EXPECT_EQ(st->steer, 0.0);
  EXPECT_EQ(st->brake, 0.0);
  EXPECT_EQ(st->handbrake, 0.0);
  EXPECT_TRUE(st->auto_gearbox);
  EXPECT_TRUE(std::isfinite(st->position_m[2]));
  EXPECT_EQ(st->tuning_revision, 0);

  auto status = c().status();
  ASSERT_TRUE(status);
  EXPECT_GE(status->malformed_messages, 15);
  EXPECT_FALSE(c().wait_ack(seventeen.seq, 10ms).has_value());
  EXPECT_GE(status->rejected_messages, static_cast<int64_t>(cases.size() + 1 + reqs.size() + 1));
}

TEST_P(BadInputTest, RetuneChangesThePhysicsAndIsReported) {
  Start(6, {"--paused"});
  ASSERT_TRUE(Step(1500).ok);  // settle at the default ride height
  auto settled = StateAt(1500);
  ASSERT_TRUE(settled);
  const double before_m = settled->wheels[0].suspension_length_m;
  EXPECT_NEAR(before_m, 0.30, 0.03);
  auto tuning0 = c().wait_for<tunesim::tuning_t>(c().tunings_, [](const auto& t) { return t.revision == 0; }, 3000ms);
  ASSERT_TRUE(tuning0);

  auto r = c().make_request(R::SET_TUNING_VALUES);
  r.text = "suspension.grounded_length_m=0.22";
  auto rep = Request(r);
  ASSERT_TRUE(rep.ok) << rep.error;
  auto j = nlohmann::json::parse(rep.payload_json);
  EXPECT_EQ(j["revision"].get<int64_t>(), 1);
  EXPECT_EQ(j["applied_tick"].get<int64_t>(), 1501);
  auto tuning1 = c().wait_for<tunesim::tuning_t>(c().tunings_, [](const auto& t) { return t.revision == 1; }, 3000ms);
  ASSERT_TRUE(tuning1);
  EXPECT_NE(tuning1->designer_toml.find("grounded_length_m = 0.22"), std::string::npos);

  // GET_TUNING reports it too.
  auto got = Simple(R::GET_TUNING);
  ASSERT_TRUE(got.ok);
  EXPECT_EQ(nlohmann::json::parse(got.payload_json)["revision"].get<int64_t>(), 1);

  ASSERT_TRUE(Step(2000).ok);
  auto after = StateAt(3500);
  ASSERT_TRUE(after);
  EXPECT_EQ(after->tuning_revision, 1);
  EXPECT_NEAR(after->wheels[0].suspension_length_m, 0.22, 0.03);
  EXPECT_GT(before_m - after->wheels[0].suspension_length_m, 0.04);

  // An invalid retune changes nothing.
  r = c().make_request(R::SET_TUNING_VALUES);
  r.text = "suspension.grounded_length_m=5";
  rep = Request(r);
  EXPECT_FALSE(rep.ok);
  EXPECT_NE(rep.error.find("grounded_length_m"), std::string::npos) << rep.error;
  got = Simple(R::GET_TUNING);
  EXPECT_EQ(nlohmann::json::parse(got.payload_json)["revision"].get<int64_t>(), 1);
}

INSTANTIATE_TEST_SUITE_P(Transports, BadInputTest, ::testing::Values("lcm", "dds"), TransportName);

}  // namespace
}  // namespace tunesim::testing
