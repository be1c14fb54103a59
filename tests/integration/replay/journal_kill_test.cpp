// The journal keeps what was acknowledged: a client sends inputs one at a time (each with its
// own throttle value) to a recording daemon with --journal and records every ack; the daemon is
// killed with SIGKILL at a seeded random moment. Every acknowledged input is then in the
// journal at its applied tick with its value, and `tunesim-replay verify` accepts the journal.
// Restarting on the same path keeps the old journal (moved to FILE.1, FILE.2) byte for byte.
// Three rounds, seed 20261216. LCM port 7963.
#include <sys/wait.h>

#include <cstdio>
#include <random>

#include <nlohmann/json.hpp>

#include "../server/server_fixture.hpp"
#include "files_support.hpp"
#include "tests/support/child_process.hpp"
#include "sim_server/replay/replay_file.hpp"
#include "sim_server/replay/world_processors.hpp"

namespace tunesim::testing {
namespace {

using json = nlohmann::json;

// Runs argv (no shell); the exit status and stdout.
std::pair<int, std::string> run(const std::vector<std::string>& argv) {
  const test::ProcessResult r = test::run_process(argv);
  return {r.exit_code, r.out};
}

struct Acked {
  int64_t seq;
  double throttle;
  int64_t tick;
};

class JournalKillTest : public ServerTest {};

TEST_P(JournalKillTest, AcknowledgedInputsSurviveKillMinus9AndRestartsKeepOldJournals) {
  TempDir sandbox;
  const std::string journal = sandbox / "run.tsj";
  SnapshotRegistry reg;
  register_world_processors(reg);
  std::mt19937 rng(20261216);
  std::uniform_int_distribution<int> kill_after_ms(300, 1500);
  std::vector<std::string> kept;  // journal bytes of earlier rounds, in order

  for (int round = 0; round < 3; ++round) {
    SCOPED_TRACE("round " + std::to_string(round));
    Start(263, {"--journal", journal, "--data-dir", sandbox / "data"});
    // The earlier rounds' journals are kept as run.tsj.1, run.tsj.2, unchanged.
    for (size_t i = 0; i < kept.size(); ++i)
      EXPECT_EQ(read_bytes(journal + "." + std::to_string(i + 1)), kept[i]) << "journal of round " << i;

    const int budget_ms = kill_after_ms(rng);
    const auto t_kill = Clock::now() + std::chrono::milliseconds(budget_ms);
    std::vector<Acked> acked;
    int64_t k = 0;
    while (Clock::now() < t_kill) {
      auto in = c().make_input();
      in.value_mask = tunesim::input_t::THROTTLE;
      in.throttle = static_cast<double>(++k % 997) / 997.0;  // distinct from its neighbours
      c().send_input(in);
      auto ack = c().wait_ack(in.seq, 1000ms);
      ASSERT_TRUE(ack && ack->ok) << "input " << in.seq << (ack ? ": " + ack->error : ": no ack");
      acked.push_back({in.seq, in.throttle, ack->applied_tick});
    }
    ASSERT_EQ(server_->signal_and_wait(SIGKILL, 3000ms), 128 + SIGKILL);
    ASSERT_GT(acked.size(), 20u);

    auto lr = read_recording(journal, reg);
    ASSERT_TRUE(lr.ok()) << lr.error().message;
    const History& h = lr->recording.history;
    EXPECT_GE(h.last_tick(), static_cast<uint64_t>(acked.back().tick)) << "the last acknowledged tick is in the journal";
    size_t present = 0;
    for (const auto& a : acked) {
      if (static_cast<uint64_t>(a.tick) > h.last_tick()) continue;  // counted by the EXPECT above
      EXPECT_EQ(h.values_at(static_cast<uint64_t>(a.tick)).throttle, a.throttle) << "seq " << a.seq << " tick " << a.tick;
      ++present;
    }
    EXPECT_EQ(present, acked.size());
    auto [code, out] = run({std::string(TUNESIM_BIN_DIR) + "/tunesim-replay", "verify", journal, "--json"});
    EXPECT_EQ(code, 0) << out;
    EXPECT_TRUE(json::parse(out)["ok"].get<bool>()) << out;
    kept.push_back(read_bytes(journal));
    client_.reset();
    server_.reset();
  }
  // Every journal of every round still verifies.
  for (size_t i = 1; i < kept.size(); ++i) {
    auto [code, out] = run({std::string(TUNESIM_BIN_DIR) + "/tunesim-replay", "verify", journal + "." + std::to_string(i), "--json"});
    EXPECT_EQ(code, 0) << out;
  }
}

// While paused nothing ticks, so nothing new reaches the journal: an input acknowledged then
// would be a promise that kill -9 breaks. Phase 1: pause, send 5 inputs, collect every ack that
// arrives within 500 ms, kill -9: each of those acks must name a tick that is in the journal
// with that input's throttle (before the fix 5 acks arrived for tick paused_tick + 1, which was
// never journaled). Phase 2 (a new daemon): pause, send 5 inputs, STEP 1: all 5 are then
// acknowledged for the stepped tick, and after kill -9 the journal holds that tick with the
// last input's throttle (inputs of one client applied at one tick: the last one wins).
TEST_P(JournalKillTest, InputsAckedWhilePausedAreInTheJournal) {
  TempDir sandbox;
  SnapshotRegistry reg;
  register_world_processors(reg);
  for (int phase = 1; phase <= 2; ++phase) {
    SCOPED_TRACE("phase " + std::to_string(phase));
    const std::string journal = sandbox / ("paused" + std::to_string(phase) + ".tsj");
    Start(264, {"--journal", journal, "--data-dir", sandbox / "data"});
    ASSERT_TRUE(Request(c().make_request(tunesim::request_t::PAUSE)).ok);
    std::vector<tunesim::input_t> sent;
    for (int i = 0; i < 5; ++i) {
      auto in = c().make_input();
      in.value_mask = tunesim::input_t::THROTTLE;
      in.throttle = 0.1 * (i + 1);
      c().send_input(in);
      sent.push_back(in);
    }
    if (phase == 2) {
      ASSERT_TRUE(Step(1).ok);
    }
    std::vector<Acked> acked;
    for (const auto& in : sent) {
      auto ack = c().wait_ack(in.seq, phase == 1 ? 500ms : 3000ms);
      if (!ack) continue;
      ASSERT_TRUE(ack->ok) << ack->error;
      acked.push_back({in.seq, in.throttle, ack->applied_tick});
    }
    if (phase == 2) {
      ASSERT_EQ(acked.size(), sent.size()) << "after STEP every input is acknowledged";
    }
    ASSERT_EQ(server_->signal_and_wait(SIGKILL, 3000ms), 128 + SIGKILL);

    auto lr = read_recording(journal, reg);
    ASSERT_TRUE(lr.ok()) << lr.error().message;
    const History& h = lr->recording.history;
    for (const auto& a : acked) {
      ASSERT_LE(static_cast<uint64_t>(a.tick), h.last_tick()) << "seq " << a.seq << " acked for tick " << a.tick
                                                              << " but the journal ends at " << h.last_tick();
    }
    if (!acked.empty()) {
      EXPECT_EQ(h.values_at(static_cast<uint64_t>(acked.back().tick)).throttle, sent.back().throttle);
    }
    client_.reset();
    server_.reset();
  }
}

INSTANTIATE_TEST_SUITE_P(Lcm, JournalKillTest, ::testing::Values("lcm"), TransportName);

}  // namespace
}  // namespace tunesim::testing
