// A DDS reader that stops acknowledging must not stall the sim thread. A second process (the
// `tunesim spy` CLI reading INPUT_ACK with a reliable reader) is stopped with SIGSTOP; clients
// then stream inputs at ~2,000 per second for 6 s without waiting for acks. Each input needs an
// INPUT_ACK write on the sim thread; the stopped reader acknowledges none, so the writer's
// history fills (Cyclone 0.10 grows its high watermark from 30 kB to at most 500 kB). Before
// the fix every later write waited max_blocking_time (50 ms), so a tick with k acks to publish
// took k x 50 ms and the loop fell to a few ticks per second. Now the write fails at once, the
// ack is dropped and counted. Checks: over the last 3 s the loop advanced >= 500 ticks per
// second of wall time (1 kHz nominal; the bound leaves room for a loaded 2-core machine), and
// STATUS counts publish_failed.INPUT_ACK (the history really was full: the fault path ran).
#include <fcntl.h>

#include "server_fixture.hpp"

namespace tunesim::testing {
namespace {

int64_t reason(const tunesim::status_t& s, const std::string& name) {
  for (int32_t i = 0; i < s.reason_count; ++i)
    if (s.reasons[i] == name) return s.reason_counts[i];
  return 0;
}

class DdsStoppedReaderTest : public ServerTest {};

TEST_P(DdsStoppedReaderTest, AReaderThatStopsAcknowledgingDoesNotStallTheLoop) {
  Start(43);
  // The INPUT_ACK writer exists once an ack was published; the spy then discovers and reads it.
  auto first = c().make_input();
  first.value_mask = tunesim::input_t::THROTTLE;
  first.throttle = 0.2;
  c().send_input(first);
  ASSERT_TRUE(c().wait_ack(first.seq)) << "no ack before the test started";

  const pid_t spy = fork();
  if (spy == 0) {
    const int devnull = open("/dev/null", O_WRONLY);
    if (devnull >= 0) {
      dup2(devnull, STDOUT_FILENO);
      dup2(devnull, STDERR_FILENO);
    }
    const std::string bin = std::string(TUNESIM_BIN_DIR) + "/tunesim";
    const std::string domain = std::to_string(ep_.dds_domain());
    const std::string key = test_key_file();
    execl(bin.c_str(), "tunesim", "--transport", "dds", "--dds-domain", domain.c_str(), "--key-file", key.c_str(),
          "spy", "--once", "--duration", "120", "--no-detail", "--pattern", "TUNESIM/sim/INPUT_ACK",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  ASSERT_GT(spy, 0);
  std::this_thread::sleep_for(2000ms);  // discovery, and the spy's typed readers matched
  ASSERT_EQ(kill(spy, SIGSTOP), 0);

  auto tick_now = [&]() -> int64_t {
    auto s = LatestState();
    return s ? static_cast<int64_t>(s->tick) : -1;
  };
  // Three senders with 63-character client ids (each ack ~150 bytes), 2 inputs each per 3 ms:
  // ~2,000 acks/s, so even at Cyclone's largest high watermark (500 kB) the history is full
  // within about 2 s. The rate is measured over the last 3 s of 6.
  std::vector<std::string> ids;
  for (int k = 0; k < 3; ++k) ids.push_back(std::string(61, static_cast<char>('a' + k)) + "-" + std::to_string(k));
  std::vector<int64_t> seqs(ids.size(), 0);
  int64_t tick_at_3s = -1;
  Clock::time_point t_at_3s;
  const auto start = Clock::now();
  auto next = start;
  while (Clock::now() - start < 6000ms) {
    std::this_thread::sleep_until(next);
    next += 3ms;
    for (size_t k = 0; k < ids.size(); ++k) {
      for (int j = 0; j < 2; ++j) {
        auto in = c().make_input();
        in.client_id = ids[k];
        in.seq = ++seqs[k];
        in.value_mask = tunesim::input_t::THROTTLE;
        in.throttle = 0.3;
        c().send_input(in);
      }
    }
    if (tick_at_3s < 0 && Clock::now() - start >= 3000ms) {
      tick_at_3s = tick_now();
      t_at_3s = Clock::now();
    }
  }
  const int64_t tick_end = tick_now();
  const double wall_s = std::chrono::duration<double>(Clock::now() - t_at_3s).count();
  auto status = c().status();
  kill(spy, SIGKILL);
  int st = 0;
  waitpid(spy, &st, 0);

  ASSERT_GE(tick_at_3s, 0);
  const double rate = static_cast<double>(tick_end - tick_at_3s) / wall_s;
  EXPECT_GE(rate, 500.0) << "ticks " << tick_at_3s << " -> " << tick_end << " in " << wall_s << " s";
  ASSERT_TRUE(status) << "no STATUS while the reader was stopped";
  EXPECT_GT(reason(*status, "publish_failed.INPUT_ACK"), 0) << "the stopped reader never filled the writer's history";
}

INSTANTIATE_TEST_SUITE_P(Dds, DdsStoppedReaderTest, ::testing::Values("dds"), TransportName);

}  // namespace
}  // namespace tunesim::testing
