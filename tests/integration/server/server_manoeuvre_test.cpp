// RUN_MANOEUVRE against a real daemon: the reply carries the metrics, equal to tunesim-eval's
// for the same tuning (the daemon runs the same code on a copy of its world); the live STATE
// tick keeps advancing at its rate while the run goes on off the sim thread; and the live
// simulation is not disturbed: the state after STEP 500, RUN_MANOEUVRE, STEP 500 equals, byte
// for byte, that of a daemon that only stepped 1000.
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>

#include "server_fixture.hpp"
#include "tests/support/child_process.hpp"

namespace tunesim::testing {
namespace {

using Bytes = std::vector<uint8_t>;

class ManoeuvreRequestTest : public ServerTest {
 protected:
  tunesim::reply_t RunManoeuvre(const std::string& name) {
    auto r = c().make_request(tunesim::request_t::RUN_MANOEUVRE);
    r.text = name;
    auto rep = c().request(r, 60000ms);
    EXPECT_TRUE(rep) << "no reply to RUN_MANOEUVRE " << name << ": " << rep.error().message;
    return rep ? *rep : tunesim::reply_t{};
  }
  // The STATE at `tick` (published by STEP while paused), encoded, authentication trailer zeroed.
  Bytes StateBytesAt(int64_t tick) {
    auto s = StateAt(tick);
    EXPECT_TRUE(s.has_value()) << "no STATE at tick " << tick;
    if (!s) return {};
    s->auth_counter = 0;
    std::fill(std::begin(s->auth_tag), std::end(s->auth_tag), int8_t{0});
    return transport::encode_message(*s);
  }
};

nlohmann::json offline_metrics(const std::string& manoeuvre) {
  const test::ProcessResult r =
      test::run_process({std::string(TUNESIM_BIN_DIR) + "/tunesim-eval", manoeuvre, "--json", "--tuning",
                         std::string(TUNESIM_SOURCE_DIR) + "/data/tunings/default.toml"});
  EXPECT_EQ(r.exit_code, 0) << "tunesim-eval " << manoeuvre << ": " << r.err << r.error;
  return nlohmann::json::parse(r.out, nullptr, false);
}

TEST_P(ManoeuvreRequestTest, RepliesWithTheOfflineMetricsWhileTheLiveTickGoesOn) {
  Start(18);
  ASSERT_TRUE(c().wait_for<tunesim::state_t>(c().states_, [](const tunesim::state_t&) { return true; }, 3000ms));
  const auto t0 = std::chrono::steady_clock::now();
  const int64_t tick0 = LatestState()->tick;
  const tunesim::reply_t rep = RunManoeuvre("lap");
  const auto t1 = std::chrono::steady_clock::now();
  ASSERT_TRUE(rep.ok) << rep.error;
  // STATE comes every 10 ticks; take the newest one that arrived.
  std::this_thread::sleep_for(20ms);
  const int64_t tick1 = LatestState()->tick;
  const double wall_s = std::chrono::duration<double>(t1 - t0).count();

  const nlohmann::json j = nlohmann::json::parse(rep.payload_json, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << rep.payload_json;
  EXPECT_EQ(j["manoeuvre"], "lap");
  EXPECT_EQ(j["track"], "gym");
  const nlohmann::json offline = offline_metrics("lap");
  ASSERT_TRUE(offline.contains("metrics")) << offline.dump();
  EXPECT_EQ(j["metrics"], offline["metrics"]) << "daemon: " << j["metrics"].dump() << "\noffline: " << offline["metrics"].dump();
  EXPECT_GT(j["metrics"]["lap_time_s"].get<double>(), 20.0);
  // Real time at 1 kHz: the live world advanced by the wall time of the run (and the run took
  // long enough, ~0.1 s of CPU for a 33 s lap, for that to mean something).
  EXPECT_GE(static_cast<double>(tick1 - tick0), 0.8 * 1000 * wall_s - 30)
      << "live ticks " << tick1 - tick0 << " in " << wall_s << " s while the manoeuvre ran";
  EXPECT_GT(tick1 - tick0, 20);
}

TEST_P(ManoeuvreRequestTest, TheLiveSimulationIsNotDisturbed) {
  Start(19, {"--paused"});
  ASSERT_TRUE(Step(1000).ok);
  const Bytes undisturbed = StateBytesAt(1000);
  client_.reset();
  server_.reset();

  Start(20, {"--paused"});
  ASSERT_TRUE(Step(500).ok);
  const tunesim::reply_t rep = RunManoeuvre("settle");
  ASSERT_TRUE(rep.ok) << rep.error;
  const nlohmann::json j = nlohmann::json::parse(rep.payload_json, nullptr, false);
  EXPECT_EQ(j["tuning_tick"], 500);
  EXPECT_TRUE(j["metrics"].contains("overshoot_fraction")) << rep.payload_json;
  ASSERT_TRUE(Step(500).ok);
  const Bytes disturbed = StateBytesAt(1000);
  ASSERT_FALSE(undisturbed.empty());
  EXPECT_EQ(undisturbed, disturbed) << "the live state at tick 1000 changed because a manoeuvre ran";
}

TEST_P(ManoeuvreRequestTest, BadNamesAreRefusedNamingTheField) {
  Start(21, {"--paused"});
  tunesim::reply_t rep = RunManoeuvre("../../etc/passwd");
  EXPECT_FALSE(rep.ok);
  EXPECT_NE(rep.error.find("request_t.text = \"../../etc/passwd\" is not a manoeuvre name"), std::string::npos) << rep.error;
  rep = RunManoeuvre("no_such_manoeuvre");
  EXPECT_FALSE(rep.ok);
  EXPECT_NE(rep.error.find("(known: banked_hairpin, braking, bump, lap, launch, settle, step_steer)"), std::string::npos)
      << rep.error;
  auto st = c().status();
  ASSERT_TRUE(st.has_value());
  int64_t refused = 0;
  for (int i = 0; i < st->reason_count; ++i)
    if (st->reasons[i] == "rejected.RUN_MANOEUVRE") refused = st->reason_counts[i];
  EXPECT_EQ(refused, 2);
}

INSTANTIATE_TEST_SUITE_P(Transports, ManoeuvreRequestTest, ::testing::Values("lcm"), TransportName);

}  // namespace
}  // namespace tunesim::testing
