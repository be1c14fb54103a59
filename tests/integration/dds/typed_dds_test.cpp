// The real daemon over typed DDS, seen by a plain Cyclone DDS participant in this process that
// knows only the idlc-generated C types (as any DDS-native tool would): STATE arrives as
// tunesim::state_t samples on the topic TUNESIM/<instance>/STATE with its fields; a typed INPUT
// whose event_count disagrees with its events sequence is counted as malformed.INPUT and changes
// nothing; a well-formed typed INPUT with a wrong tag is counted under auth.bad_tag (the tag is
// verified over the re-encoded LCM bytes, so a correct tag would have passed).
#include <dds/dds.h>
#include <gtest/gtest.h>

#include <cmath>

#include "sim_server/transport/dds_config.hpp"
#include "tests/integration/server/server_harness.hpp"
#include "tunesim_types.h"

namespace tunesim::testing {
namespace {

int64_t reason(const tunesim::status_t& s, const std::string& name) {
  for (int32_t i = 0; i < s.reason_count; ++i)
    if (s.reasons[static_cast<size_t>(i)] == name) return s.reason_counts[static_cast<size_t>(i)];
  return 0;
}

class TypedDdsTest : public ::testing::Test {
 protected:
  void Start(int index) {
    ep_.transport = "dds";
    ep_.index = index;  // DDS domain 10 + index
    log_ = "/tmp/tunesim-typed-dds-" + std::to_string(index) + ".log";
    server_ = std::make_unique<ServerProcess>(ep_, std::vector<std::string>{}, log_);
    client_ = std::make_unique<TestClient>(ep_);  // creates the host-local domain in this process
    ASSERT_EQ(client_->error(), "");
    ASSERT_TRUE(client_->wait_ready()) << "no answer; see " << log_;
    participant_ = dds_create_participant(static_cast<dds_domainid_t>(ep_.dds_domain()), nullptr, nullptr);
    ASSERT_GT(participant_, 0) << dds_strretcode(participant_);
  }
  void TearDown() override {
    if (participant_ > 0) dds_delete(participant_);
    client_.reset();
    server_.reset();
  }
  dds_entity_t Topic(const dds_topic_descriptor_t* desc, const char* name) {
    const dds_entity_t t = dds_create_topic(participant_, desc, client_->channel(name).c_str(), nullptr, nullptr);
    EXPECT_GT(t, 0) << dds_strretcode(t);
    return t;
  }
  // A reliable writer, once the daemon's reader has matched it (so nothing is lost).
  dds_entity_t MatchedWriter(dds_entity_t topic) {
    dds_qos_t* q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
    const dds_entity_t w = dds_create_writer(participant_, topic, q, nullptr);
    dds_delete_qos(q);
    EXPECT_GT(w, 0);
    const auto deadline = Clock::now() + 10s;
    dds_publication_matched_status_t st{};
    while (Clock::now() < deadline) {
      dds_get_publication_matched_status(w, &st);
      if (st.current_count > 0) break;
      std::this_thread::sleep_for(20ms);
    }
    EXPECT_GT(st.current_count, 0u) << "the daemon's INPUT reader never matched";
    std::this_thread::sleep_for(200ms);  // the reader's side of the match
    return w;
  }
  std::optional<tunesim::status_t> StatusWhere(std::function<bool(const tunesim::status_t&)> pred) {
    const auto deadline = Clock::now() + 10s;
    std::optional<tunesim::status_t> last;
    while (Clock::now() < deadline) {
      last = client_->status();
      if (last && pred(*last)) return last;
    }
    return last;
  }

  Endpoint ep_;
  std::string log_;
  std::unique_ptr<ServerProcess> server_;
  std::unique_ptr<TestClient> client_;
  dds_entity_t participant_ = 0;
};

TEST_F(TypedDdsTest, PlainDdsReaderSeesStateFields) {
  Start(35);
  const dds_entity_t topic = Topic(&tunesim_state_t_desc, "STATE");
  const dds_entity_t reader = dds_create_reader(participant_, topic, nullptr, nullptr);
  ASSERT_GT(reader, 0);
  std::vector<tunesim_state_t> got;
  const auto deadline = Clock::now() + 10s;
  while (got.size() < 20 && Clock::now() < deadline) {
    void* samples[8] = {nullptr};
    dds_sample_info_t infos[8];
    const int n = dds_take(reader, samples, infos, 8, 8);
    for (int k = 0; k < n; ++k)
      if (infos[k].valid_data) {
        tunesim_state_t s = *static_cast<const tunesim_state_t*>(samples[k]);
        s.clamp_names._buffer = nullptr;  // the loan's pointers end with the loan
        s.clamp_ticks._buffer = nullptr;
        s.clamp_requested_n_s_per_m._buffer = nullptr;
        s.clamp_allowed_n_s_per_m._buffer = nullptr;
        got.push_back(s);
      }
    if (n > 0) dds_return_loan(reader, samples, n);
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_GE(got.size(), 20u) << "no typed STATE samples; see " << log_;
  // 1 kHz ticks published at 100 Hz: ticks grow, sim time is tick * dt, the car stands on its
  // wheels (compression of a loaded spring strictly between extended 0 and bump stop 1), and
  // the sample carries the daemon's authentication trailer.
  for (size_t i = 1; i < got.size(); ++i) EXPECT_GT(got[i].tick, got[i - 1].tick);
  const tunesim_state_t& s = got.back();
  EXPECT_DOUBLE_EQ(s.tick_dt_s, 0.001);
  EXPECT_NEAR(s.sim_time_s, static_cast<double>(s.tick) * s.tick_dt_s, 1e-9);
  for (const tunesim_wheel_t& w : s.wheels) {
    EXPECT_GT(w.suspension_compression, 0.0);
    EXPECT_LT(w.suspension_compression, 1.0);
  }
  EXPECT_TRUE(std::isfinite(s.speed_m_per_s));
  EXPECT_GT(s.auth_counter, 0);
  bool tagged = false;
  for (uint8_t b : s.auth_tag) tagged = tagged || b != 0;
  EXPECT_TRUE(tagged);
}

TEST_F(TypedDdsTest, InconsistentTypedInputIsMalformedAndBadTagIsRejected) {
  Start(36);
  const auto st0 = client_->status();
  ASSERT_TRUE(st0.has_value());
  const dds_entity_t topic = Topic(&tunesim_input_t_desc, "INPUT");
  const dds_entity_t writer = MatchedWriter(topic);

  char client[] = "typed-hostile";
  uint8_t events[2] = {1, 2};
  tunesim_input_t in{};
  in.client_id = client;
  in.seq = 1;
  in.value_mask = 1;
  in.throttle = 1.0;
  in.events._buffer = events;
  in.events._length = in.events._maximum = 2;
  in.event_count = 5;  // says 5, carries 2
  constexpr int kMalformed = 3;
  for (int i = 0; i < kMalformed; ++i) {
    in.seq = 1 + i;
    ASSERT_EQ(dds_write(writer, &in), DDS_RETCODE_OK);
  }
  auto st1 = StatusWhere([&](const tunesim::status_t& s) {
    return reason(s, "malformed.INPUT") >= reason(*st0, "malformed.INPUT") + kMalformed;
  });
  ASSERT_TRUE(st1.has_value());
  EXPECT_EQ(reason(*st1, "malformed.INPUT"), reason(*st0, "malformed.INPUT") + kMalformed);
  EXPECT_EQ(st1->inputs_applied, st0->inputs_applied);
  EXPECT_EQ(reason(*st1, "auth.bad_tag"), reason(*st0, "auth.bad_tag"));

  // Well-formed, tagged with the wrong key: it reaches the tag check and fails there.
  in.event_count = 2;
  in.auth_counter = 1;  // any counter: the tag is checked first
  for (uint8_t& b : in.auth_tag) b = 0x5a;
  in.seq = 10;
  ASSERT_EQ(dds_write(writer, &in), DDS_RETCODE_OK);
  auto st2 = StatusWhere([&](const tunesim::status_t& s) { return reason(s, "auth.bad_tag") > reason(*st1, "auth.bad_tag"); });
  ASSERT_TRUE(st2.has_value());
  EXPECT_EQ(reason(*st2, "auth.bad_tag"), reason(*st1, "auth.bad_tag") + 1);
  EXPECT_EQ(reason(*st2, "malformed.INPUT"), reason(*st1, "malformed.INPUT"));
  EXPECT_EQ(st2->inputs_applied, st0->inputs_applied);
  EXPECT_TRUE(server_->running());
}

}  // namespace
}  // namespace tunesim::testing
