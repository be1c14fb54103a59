// The replay system in the real tick loop: 60 s of scripted driving with retunes and events,
// replayed from tick 0 and from a middle snapshot with every CRC matching; injected desyncs
// located at exactly their tick, component and field; revert + replay bit-exact; pause and
// step during replay; live input ignored during replay; take over.
#include "replay_test_support.hpp"
#include "sim_server/replay/replay_engine.hpp"
#include "sim_server/replay/replay_file.hpp"

namespace tunesim::test {
namespace {

constexpr uint64_t kTicks = 60000;  // 60 s at 1 kHz

class RecordedSession : public ::testing::Test {
 protected:
  // Recorded once: the file and the recorded state every 997 ticks (bytes, for bit-exact checks).
  static inline std::string file;
  static inline std::map<uint64_t, std::vector<uint8_t>> recorded_states;
  static inline HistoryInfo recorded_info;

  static void SetUpTestSuite() {
    file = temp_path("session60.tsr");
    Session s;
    ASSERT_TRUE(s.replay.set_recording(true).ok());
    for (uint64_t t = 0; t < kTicks; ++t) {
      s.drive(1);
      if (s.loop.world().tick % 997 == 0) recorded_states[s.loop.world().tick] = s.snapshot().bytes;
    }
    recorded_info = s.replay.history_info();
    const auto saved = s.replay.save(file);
    ASSERT_TRUE(saved.ok()) << saved.error().message;
  }

  // A fresh session with the recorded file loaded (positioned at tick 0, replaying).
  std::unique_ptr<Session> loaded(ReplayConfig cfg = default_config()) {
    auto s = std::make_unique<Session>(std::move(cfg));
    const auto r = s->replay.load(file);
    EXPECT_TRUE(r.ok()) << r.error().message;
    if (r.ok()) {
      EXPECT_EQ(r->warning, "");  // same build
    }
    return s;
  }
};

TEST_F(RecordedSession, RecordingHasOneSnapshotCrcPerHundredTicks) {
  EXPECT_EQ(recorded_info.first_tick, 0u);
  EXPECT_EQ(recorded_info.last_tick, kTicks);
  EXPECT_EQ(recorded_info.snapshot_count, kTicks / 100 + 1);
  EXPECT_EQ(recorded_info.mode, ReplayMode::Recording);
  EXPECT_GT(recorded_info.memory_bytes, 0u);
}

TEST_F(RecordedSession, ReplayFromTickZeroMatchesEveryCrc) {
  auto s = loaded();
  ASSERT_TRUE(s->replay.replay(std::nullopt, std::nullopt).ok());
  EXPECT_EQ(s->replay.mode(), ReplayMode::Replaying);
  std::map<uint64_t, std::vector<uint8_t>> seen;
  for (uint64_t i = 0; i < kTicks; ++i) {
    ASSERT_EQ(s->run_ticks(1), 1u) << "stopped at " << s->loop.world().tick;
    if (auto it = recorded_states.find(s->loop.world().tick); it != recorded_states.end()) {
      ASSERT_EQ(s->snapshot().bytes, it->second) << "tick " << it->first;
    }
  }
  EXPECT_FALSE(s->replay.last_desync().has_value());
  EXPECT_EQ(s->replay.history_info().snapshots_compared, kTicks / 100);
  EXPECT_TRUE(s->loop.paused());  // stopped at the end of history
  EXPECT_EQ(s->run_ticks(5), 0u);
}

TEST_F(RecordedSession, ReplayFromAMiddleSnapshotMatchesEveryCrc) {
  auto s = loaded();
  ASSERT_TRUE(s->replay.replay(30000, std::nullopt).ok());
  EXPECT_EQ(s->loop.world().tick, 30000u);
  EXPECT_EQ(s->run_ticks(kTicks), kTicks - 30000);
  EXPECT_FALSE(s->replay.last_desync().has_value());
  EXPECT_EQ(s->replay.history_info().snapshots_compared, (kTicks - 30000) / 100);
}

TEST_F(RecordedSession, OfflineVerifyMatchesEveryCrc) {
  auto lr = read_recording(file, Env::get().registry);
  ASSERT_TRUE(lr.ok());
  const auto verified = verify_recording(Env::get().registry, Env::get().track, lr->recording, {});
  ASSERT_TRUE(verified.ok()) << verified.error().message;
  const VerifyResult& r = *verified;
  EXPECT_TRUE(r.matched()) << r.desync->summary();
  EXPECT_EQ(r.ticks_simulated, kTicks);
  EXPECT_EQ(r.snapshots_compared, kTicks / 100 + 1);
}

struct DesyncCase {
  uint64_t tick;
  const char* component;
  const char* field;
};
// Shown by ctest / gtest instead of the struct's raw bytes.
void PrintTo(const DesyncCase& c, std::ostream* os) { *os << c.tick << ":" << c.component << "." << c.field; }

class InjectedDesync : public RecordedSession, public ::testing::WithParamInterface<DesyncCase> {};

TEST_P(InjectedDesync, LiveReplayReportsExactTickComponentAndField) {
  const DesyncCase c = GetParam();
  auto s = loaded();
  ASSERT_TRUE(s->replay.set_fault_injection(FaultInjection{c.tick, c.component, c.field}).ok());
  std::optional<DesyncReport> published;
  s->replay.set_desync_callback([&](const DesyncReport& d) { published = d; });
  ASSERT_TRUE(s->replay.replay(std::nullopt, std::nullopt).ok());
  s->run_ticks(kTicks);
  ASSERT_TRUE(published.has_value());
  const DesyncReport& d = *published;
  EXPECT_EQ(d.first_diverging_tick, c.tick) << d.summary();
  EXPECT_EQ(d.detected_at_tick, (c.tick + 99) / 100 * 100) << d.summary();
  ASSERT_FALSE(d.components.empty());
  EXPECT_EQ(d.components, std::vector<std::string>{c.component}) << d.summary();
  EXPECT_TRUE(d.fields_exact);
  EXPECT_EQ(d.fields_tick, c.tick);
  ASSERT_EQ(d.fields.size(), 1u) << d.summary();
  EXPECT_EQ(d.fields[0].component, c.component);
  EXPECT_EQ(d.fields[0].field, c.field);
  EXPECT_NE(d.fields[0].recorded, d.fields[0].replayed);
  // The replay stopped: paused at the detecting snapshot tick.
  EXPECT_TRUE(s->loop.paused());
  EXPECT_EQ(s->loop.world().tick, d.detected_at_tick);
  ASSERT_TRUE(s->replay.last_desync().has_value());
}

TEST_P(InjectedDesync, OfflineVerifyReportsExactTickComponentAndField) {
  const DesyncCase c = GetParam();
  auto lr = read_recording(file, Env::get().registry);
  ASSERT_TRUE(lr.ok());
  VerifyOptions opt;
  opt.fault = FaultInjection{c.tick, c.component, c.field};
  const auto verified = verify_recording(Env::get().registry, Env::get().track, lr->recording, opt);
  ASSERT_TRUE(verified.ok()) << verified.error().message;
  const VerifyResult& r = *verified;
  ASSERT_TRUE(r.desync.has_value());
  EXPECT_EQ(r.desync->first_diverging_tick, c.tick);
  ASSERT_EQ(r.desync->fields.size(), 1u) << r.desync->summary();
  EXPECT_EQ(r.desync->fields[0].field, c.field);
  EXPECT_FALSE(r.matched());
}

INSTANTIATE_TEST_SUITE_P(OnAndBetweenSnapshotTicks, InjectedDesync,
                         ::testing::Values(DesyncCase{20000, "chassis", "position_m.x"},     // on a snapshot tick
                                           DesyncCase{20037, "chassis", "velocity_m_per_s.z"},  // between
                                           DesyncCase{41201, "counters", "blocker_hits"},
                                           DesyncCase{12345, "wheels", "rl.spin_rad_per_s"},
                                           DesyncCase{7001, "tuning", "tyre.friction_coefficient"}));

TEST_F(RecordedSession, RevertAndReplayReproduceRecordedStateBitExactly) {
  auto s = loaded();
  for (uint64_t t : {29910ull, 997ull * 7, 997ull * 50, 0ull}) {  // scrub backwards and forwards
    const uint64_t target = t == 0 ? 997 : t;
    ASSERT_TRUE(s->replay.revert(target).ok());
    ASSERT_EQ(s->loop.world().tick, target);
    if (recorded_states.count(target)) {
      EXPECT_EQ(s->snapshot().bytes, recorded_states[target]);
    }
  }
  // Revert to a tick between keyframes, replay 5000 ticks, every recorded state matches.
  ASSERT_TRUE(s->replay.replay(10123, 15123).ok());
  EXPECT_EQ(s->run_ticks(10000), 5000u);
  EXPECT_EQ(s->loop.world().tick, 15123u);
  EXPECT_FALSE(s->replay.last_desync().has_value());
  ASSERT_TRUE(s->replay.revert(997 * 12).ok());
  EXPECT_EQ(s->snapshot().bytes, recorded_states[997 * 12]);
  const auto bad = s->replay.revert(kTicks + 1);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("revert.tick: 60001 outside history [0, 60000]"), std::string::npos)
      << bad.error().message;
}

TEST_F(RecordedSession, PauseAndStepDuringReplay) {
  auto s = loaded();
  ASSERT_TRUE(s->replay.replay(0, std::nullopt).ok());
  s->loop.pause();
  EXPECT_EQ(s->run_ticks(50), 0u);  // paused: nothing moves
  s->loop.step(5);
  EXPECT_EQ(s->run_ticks(50), 5u);
  EXPECT_EQ(s->loop.world().tick, 5u);
  s->loop.step(997 - 5);
  s->run_ticks(2000);
  EXPECT_EQ(s->loop.world().tick, 997u);
  EXPECT_EQ(s->snapshot().bytes, recorded_states[997]);
  s->loop.play();
  EXPECT_EQ(s->run_ticks(3000), 3000u);
  EXPECT_FALSE(s->replay.last_desync().has_value());
  EXPECT_EQ(s->replay.history_info().snapshots_compared, 39u);
}

TEST_F(RecordedSession, LiveInputIsIgnoredWhileReplaying) {
  auto s = loaded();
  ASSERT_TRUE(s->replay.replay(0, 8000).ok());
  for (int i = 0; i < 8000; ++i) {
    TickInputs& live = s->loop.live_inputs();
    live.values.throttle = 1.0;  // a client pushing throttle and resets during replay
    live.values.steer = -1.0;
    if (i % 500 == 0) live.events.push_back(InputEvent::ResetCar);
    if (i == 100) live.tuning = Env::get().params, live.tuning->gravity_m_per_s2 = 1.0;
    s->run_ticks(1);
  }
  EXPECT_EQ(s->loop.world().tick, 8000u);
  EXPECT_FALSE(s->replay.last_desync().has_value());
  EXPECT_EQ(s->replay.history_info().snapshots_compared, 80u);
  EXPECT_EQ(s->loop.world().params.gravity_m_per_s2, Env::get().params.gravity_m_per_s2);
}

TEST_F(RecordedSession, TakeoverCutsTheFutureAndContinuesRecording) {
  auto s = loaded();
  ASSERT_TRUE(s->replay.set_recording(true).ok());
  ASSERT_TRUE(s->replay.replay(0, 25050).ok());
  s->run_ticks(kTicks);
  ASSERT_EQ(s->loop.world().tick, 25050u);
  const auto t = s->replay.takeover();
  ASSERT_TRUE(t.ok()) << t.error().message;
  EXPECT_EQ(t->warning, "");
  EXPECT_EQ(s->replay.mode(), ReplayMode::Recording);
  EXPECT_EQ(s->replay.history_info().last_tick, 25050u);
  EXPECT_EQ(s->replay.history_info().snapshot_count, 251u);
  // Live again: different driving from here on is recorded.
  s->loop.play();
  for (int i = 0; i < 3000; ++i) {
    s->loop.live_inputs().values.throttle = 0.3;
    s->loop.live_inputs().values.steer = 0.2;
    s->run_ticks(1);
  }
  EXPECT_EQ(s->replay.history_info().last_tick, 28050u);
  const std::string f2 = temp_path("takeover.tsr");
  ASSERT_TRUE(s->replay.save(f2).ok());
  auto lr = read_recording(f2, Env::get().registry);
  ASSERT_TRUE(lr.ok());
  const auto verified = verify_recording(Env::get().registry, Env::get().track, lr->recording, {});
  ASSERT_TRUE(verified.ok()) << verified.error().message;
  const VerifyResult& r = *verified;
  EXPECT_TRUE(r.matched()) << r.desync->summary();
  EXPECT_EQ(r.ticks_simulated, 28050u);
  // takeover only while replaying
  EXPECT_NE(s->replay.takeover().error().message.find("allowed only while replaying"), std::string::npos);
}

TEST_F(RecordedSession, TrackMismatchIsRefusedOnLoad) {
  ReplayConfig cfg = default_config();
  cfg.track_name = "flat";
  cfg.track_toml = read_text(std::string(TUNESIM_SOURCE_DIR) + "/data/tracks/flat.toml");
  Session s(cfg);
  const auto r = s.replay.load(file);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("recorded on track 'gym'"), std::string::npos) << r.error().message;
  EXPECT_EQ(s.replay.mode(), ReplayMode::Live);
}

TEST(ReplaySystem, RequestsOutsideTheirModeGiveClearErrors) {
  Session s;
  EXPECT_NE(s.replay.revert(0).error().message.find("no history"), std::string::npos);
  EXPECT_NE(s.replay.replay(std::nullopt, std::nullopt).error().message.find("no history"), std::string::npos);
  EXPECT_NE(s.replay.snapshot_now().error().message.find("mode is live"), std::string::npos);
  EXPECT_NE(s.replay.save(temp_path("none.tsr")).error().message.find("history is empty"), std::string::npos);
  EXPECT_NE(s.replay.set_fault_injection(FaultInjection{5, "chassis", "x"}).error().message.find("not a field"), std::string::npos);
  ASSERT_TRUE(s.replay.set_recording(true).ok());
  s.drive(250);
  EXPECT_TRUE(s.replay.snapshot_now().ok());
  const auto bad_save = s.replay.save("/nonexistent_dir_for_tunesim/x.tsr");
  ASSERT_FALSE(bad_save.ok());
  EXPECT_NE(bad_save.error().message.find("cannot create /nonexistent_dir_for_tunesim/x.tsr."), std::string::npos)
      << bad_save.error().message;
  EXPECT_NE(s.replay.load("").error().message.find("load.path: empty"), std::string::npos);
  EXPECT_EQ(s.replay.mode(), ReplayMode::Recording);  // failed requests change nothing
  EXPECT_EQ(s.replay.history_info().keyframe_count, 4u);  // 0, 100, 200, 250
  EXPECT_NE(s.replay.replay(100, 50).error().message.find("replay.to: 50 outside [100, 250]"), std::string::npos);
  ASSERT_TRUE(s.replay.clear_history().ok());
  EXPECT_EQ(s.replay.history_info().first_tick, 250u);
  EXPECT_EQ(s.replay.history_info().last_tick, 250u);
  ASSERT_TRUE(s.replay.set_recording(false).ok());
  s.drive(10);
  EXPECT_EQ(s.replay.mode(), ReplayMode::Live);
  EXPECT_EQ(s.replay.history_info().last_tick, 250u);
  const auto again = s.replay.set_recording(true);
  ASSERT_TRUE(again.ok());
  EXPECT_NE(again->warning.find("history restarted at tick 260"), std::string::npos) << again->warning;
}

TEST(ReplaySystem, SnapshotEveryTickAndThinningBudget) {
  ReplayConfig cfg = default_config();
  cfg.snapshot_interval_ticks = 1;
  cfg.keyframe_budget_bytes = 2u << 20;
  Session s(cfg);
  ASSERT_TRUE(s.replay.set_recording(true).ok());
  s.drive(3000);
  const HistoryInfo info = s.replay.history_info();
  EXPECT_EQ(info.snapshot_count, 3001u);
  EXPECT_LT(info.keyframe_count, 3001u);  // thinned
  EXPECT_GT(info.keyframe_count, 100u);
  ASSERT_TRUE(s.replay.replay(0, std::nullopt).ok());
  EXPECT_EQ(s.run_ticks(3000), 3000u);
  EXPECT_FALSE(s.replay.last_desync().has_value());
  EXPECT_EQ(s.replay.history_info().snapshots_compared, 3000u);
  // Revert into a thinned region (re-simulates from the keyframe before it).
  ASSERT_TRUE(s.replay.revert(1111).ok());
  EXPECT_EQ(s.loop.world().tick, 1111u);
}

}  // namespace
}  // namespace tunesim::test
