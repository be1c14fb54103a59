// Through the real daemon, under load: a flood of INPUT from two publishers neither starves a
// well-behaved client nor leaves stale control behind, drops are counted by reason, memory
// stays bounded; an unpaced flooder is blocked and held back; and a car pinned against a
// blocker does not flood EVENTS.
// Bounds are properties a correct server meets on a loaded 2-core machine with wide margin;
// the exact figures are measured by `tunesim-server-bench flood`.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "server_fixture.hpp"

namespace tunesim::testing {
namespace {

using R = tunesim::request_t;
constexpr int64_t kMs = 1'000'000;

double rss_mib(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return -1;
}

class OverloadTest : public ServerTest {};

// The well-behaved client: n inputs at 100 Hz (throttle 0.1), each one's send time kept in sent.
void send_at_100_hz(TestClient& client, int n, std::mutex& m, std::map<int64_t, int64_t>& sent) {
  auto next = Clock::now();
  for (int i = 0; i < n; ++i) {
    std::this_thread::sleep_until(next);
    next += 10ms;
    auto in = client.make_input();
    in.value_mask = tunesim::input_t::THROTTLE;
    in.throttle = 0.1;
    {
      std::lock_guard<std::mutex> lock(m);
      sent[in.seq] = transport::monotonic_ns();
    }
    client.send_input(in);
  }
}

TEST_P(OverloadTest, AFloodNeitherStarvesAWellBehavedClientNorLeavesStaleControl) {
#if defined(__SANITIZE_ADDRESS__)
  // Under ASan (scripts/sanitize.sh) freed memory waits in a quarantine before reuse, 256 MiB by
  // default, and the daemon's resident size would show it: a small one keeps the bound below
  // about the daemon. Only its children read the changed options.
  const char* asan = std::getenv("ASAN_OPTIONS");
  ::setenv("ASAN_OPTIONS", (std::string(asan ? asan : "") + ":quarantine_size_mb=16").c_str(), 1);
#endif
  Start(22);
  const std::string flood_prefix = "flood-" + std::to_string(::getpid()) + "-";
  std::mutex m;
  std::map<int64_t, int64_t> good_sent, good_acked;  // seq -> monotonic ns
  int64_t flood_end_ns = 0, last_flood_ack_ns = 0, flood_acks = 0;
  c().bus().subscribe(c().channel(channels::kInputAck), [&](const transport::ReceivedMessage& msg) {
    tunesim::input_ack_t a;
    if (!transport::decode_message(msg, a) || !a.ok) return;
    std::lock_guard<std::mutex> lock(m);
    if (a.client_id == c().client_id()) good_acked.emplace(a.seq, msg.receive_time_ns);
    if (a.client_id.rfind(flood_prefix, 0) == 0) {
      ++flood_acks;
      last_flood_ack_ns = std::max(last_flood_ack_ns, msg.receive_time_ns);
    }
  });
  std::this_thread::sleep_for(300ms);
  auto before = c().status();
  ASSERT_TRUE(before);
  const double rss_before = rss_mib(server_->pid());

  // The well-behaved client: 100 Hz for 0.5 s before, 5 s during and 1 s after the flood.
  std::atomic<bool> flooding{true};
  std::thread good([&] { send_at_100_hz(c(), 650, m, good_sent); });
  std::this_thread::sleep_for(500ms);
  // Two flooders, each on its own bus, at 10,000 inputs/s for 5 s: five times what one client
  // may send. (Unpaced, LCM senders on this host outrun the daemon's socket reads and the kernel
  // drops datagrams of every sender alike, before the server sees them; the bench measures that.)
  std::vector<std::thread> flooders;
  std::atomic<int64_t> flood_sent{0};
  for (int k = 0; k < 2; ++k)
    flooders.emplace_back([&, k] {
      auto made = transport::make_bus(ep_.options());
      if (!made) return;
      std::unique_ptr<transport::Bus> bus = std::move(*made);
      tunesim::input_t in{};
      in.client_id = flood_prefix + std::to_string(k);
      in.value_mask = tunesim::input_t::THROTTLE;
      const auto end = Clock::now() + 5s;
      auto next = Clock::now();
      for (int64_t n = 0; n < 50'000 && Clock::now() < end; ++n) {
        if (n % 100 == 0) {
          std::this_thread::sleep_until(next);
          next += 10ms;
        }
        in.seq = n;
        in.throttle = (n % 10) / 10.0;
        (void)transport::publish_message(*bus, c().channel(channels::kInput), in);
        ++flood_sent;
      }
    });
  for (auto& t : flooders) t.join();
  {
    std::lock_guard<std::mutex> lock(m);
    flood_end_ns = transport::monotonic_ns();
  }
  flooding = false;
  good.join();
  std::this_thread::sleep_for(1000ms);
  const double rss_after = rss_mib(server_->pid());
  auto after = c().status();
  ASSERT_TRUE(after);
  ASSERT_TRUE(server_->running());

  std::lock_guard<std::mutex> lock(m);
  // Every input of the well-behaved client is applied and acknowledged, none later than 1 s.
  int64_t missing = 0, slow = 0;
  for (auto& [seq, t0] : good_sent) {
    auto it = good_acked.find(seq);
    if (it == good_acked.end()) ++missing;
    else if (it->second - t0 > 1000 * kMs) ++slow;
  }
  std::printf("flood: %lld inputs sent by 2 flooders, %lld applied; good client %zu sent, %lld missing, %lld slower than 1 s\n",
              static_cast<long long>(flood_sent.load()), static_cast<long long>(flood_acks), good_sent.size(),
              static_cast<long long>(missing), static_cast<long long>(slow));
  EXPECT_LE(missing, 13) << "more than 2 % of the well-behaved client's inputs were not acknowledged";
  EXPECT_EQ(slow, 0);
  // Nothing of the flood is applied more than 0.5 s after it ended.
  EXPECT_LT(last_flood_ack_ns - flood_end_ns, 500 * kMs);
  // The flood was throttled, and every drop is counted by reason: the reasons sum to the totals.
  EXPECT_GT(after->dropped_messages, before->dropped_messages);
  int64_t reasons = 0;
  for (int64_t n : after->reason_counts) reasons += n;
  EXPECT_EQ(reasons, after->malformed_messages + after->rejected_messages + after->dropped_messages);
  // Each flooder is held to about its 2000/s (+ a 200 burst): far less than it sent.
  EXPECT_LT(flood_acks, 2 * (2000 * 6 + 200));
  EXPECT_LT(after->inputs_applied - before->inputs_applied, flood_sent.load() + 650);
  // Memory stays bounded.
  std::printf("RSS %.1f MiB before, %.1f MiB after\n", rss_before, rss_after);
  EXPECT_LT(rss_after - rss_before, 50.0);
}

// A plane with a large bollard 10 m ahead of the start: throttle held pins the car against it.
std::string write_pin_track() {
  const std::string path = "/tmp/tunesim-pin-track-" + std::to_string(::getpid()) + ".toml";
  std::ofstream f(path);
  f << "name = \"pin\"\ntype = \"plane\"\n[[bollard]]\nu_m = 10.0\nv_m = 0.0\nradius_m = 1.0\nheight_m = 1.0\n";
  return path;
}

TEST_P(OverloadTest, ACarPinnedAgainstABlockerReportsStartAndEndNotEveryTick) {
  const std::string track = write_pin_track();
  Start(23, {"--track", track});
  auto in = c().make_input();
  in.value_mask = tunesim::input_t::THROTTLE;
  in.throttle = 0.6;
  c().send_input(in);
  ASSERT_TRUE(c().wait_ack(in.seq));
  // Pinned against the bollard for 5 s after the hit.
  auto hit = c().wait_for<tunesim::state_t>(c().states_, [](const tunesim::state_t& s) { return s.blocker_contact; }, 8000ms);
  ASSERT_TRUE(hit) << "the car never reached the bollard";
  const size_t events_from = c().count(c().events_);
  const auto t0 = Clock::now();
  std::this_thread::sleep_for(5s);
  const double pinned_s = std::chrono::duration<double>(Clock::now() - t0).count();
  auto pinned = LatestState();
  ASSERT_TRUE(pinned);
  EXPECT_TRUE(pinned->blocker_contact);
  EXPECT_GT(pinned->blocker_contact_ticks, 4000);  // STATE carries the condition's ticks
  // Reset: every running condition ends at once, with its tick count.
  auto reset = c().make_input();
  reset.value_mask = tunesim::input_t::THROTTLE;
  reset.throttle = 0;
  reset.events = {tunesim::input_t::EVENT_RESET_CAR};
  reset.event_count = 1;
  c().send_input(reset);
  ASSERT_TRUE(c().wait_ack(reset.seq));
  std::this_thread::sleep_for(500ms);

  const auto all = c().snapshot(c().events_);
  const size_t during = std::min(all.size(), c().count(c().events_)) - events_from;
  std::printf("EVENTS messages while pinned: %zu in %.1f s\n", during, pinned_s);
  EXPECT_LE(static_cast<double>(during), 100.0 * pinned_s + 10);  // the budget: 100/s after a burst of 10
  bool start = false, end = false;
  int64_t end_ticks = 0;
  for (const auto& ev : all)
    for (const auto& e : ev.events) {
      start = start || e.name == "BLOCKER_HIT";
      if (e.name == "BLOCKER_CONTACT_ENDED") {
        end = true;
        end_ticks = static_cast<int64_t>(e.value);
        EXPECT_NE(e.text.find("\"ticks\":" + std::to_string(end_ticks)), std::string::npos) << e.text;
      }
    }
  EXPECT_TRUE(start);
  EXPECT_TRUE(end);
  EXPECT_GT(end_ticks, 4000) << "the contact lasted the 5 s pinned";
  // No condition is reported once per tick: each kind-and-wheel starts at most a few times.
  std::map<std::pair<std::string, int>, int> starts;
  for (size_t i = events_from; i < all.size(); ++i)
    for (const auto& e : all[i].events) ++starts[{e.name, e.wheel}];
  for (auto& [k, n] : starts) EXPECT_LT(n, 50) << k.first << " wheel " << k.second;
  std::remove(track.c_str());
}

// One publisher as fast as it can (unpaced) for 3 s: found over its bucket while the daemon is
// behind, it is blocked in the kernel (LCM: its address and port; DDS: its participant), so the
// well-behaved client's inputs do not queue behind its datagrams. Over DDS the blocked writer
// gets no acknowledgements and its writes time out: it is held back, not merely dropped.
TEST_P(OverloadTest, AnUnpacedFlooderIsBlockedWhileAWellBehavedClientIsServed) {
  Start(31);  // a domain of its own: no writer here has a reader left over from another test
  const std::string flooder_id = "unpaced-" + std::to_string(::getpid());
  std::mutex m;
  std::map<int64_t, int64_t> good_sent, good_acked;  // seq -> monotonic ns
  int64_t flood_acks = 0;
  c().bus().subscribe(c().channel(channels::kInputAck), [&](const transport::ReceivedMessage& msg) {
    tunesim::input_ack_t a;
    if (!transport::decode_message(msg, a) || !a.ok) return;
    std::lock_guard<std::mutex> lock(m);
    if (a.client_id == c().client_id()) good_acked.emplace(a.seq, msg.receive_time_ns);
    if (a.client_id == flooder_id) ++flood_acks;
  });
  std::this_thread::sleep_for(300ms);
  // The flooder is a process of its own, as a hostile client is (over DDS, participants of one
  // process share datagrams: a block of one would also hold the others' acknowledgements back).
  test::ProcessResult flood;
  std::thread flooder([&] {
    std::this_thread::sleep_for(250ms);
    const std::string endpoint = GetParam() == "lcm" ? ep_.options().lcm_url : std::to_string(ep_.dds_domain());
    flood = test::run_process({std::string(TUNESIM_BIN_DIR) + "/tunesim-test-flooder", GetParam(), endpoint,
                               test_key_file(), c().channel(channels::kInput), flooder_id, "3"},
                              30.0);
  });
  send_at_100_hz(c(), 350, m, good_sent);  // 3.5 s
  flooder.join();
  std::this_thread::sleep_for(500ms);
  ASSERT_TRUE(server_->running());
  ASSERT_TRUE(flood.ok()) << flood.error << flood.err;
  long long flood_sent = 0, flood_failed = 0;
  ASSERT_EQ(std::sscanf(flood.out.c_str(), "sent %lld failed %lld", &flood_sent, &flood_failed), 2) << flood.out;

  std::lock_guard<std::mutex> lock(m);
  int64_t missing = 0, slow = 0;
  std::string missing_at;  // the first ones, relative to the first input sent (ms)
  for (auto& [seq, t0] : good_sent) {
    auto it = good_acked.find(seq);
    if (it == good_acked.end() && ++missing <= 10)
      missing_at += " " + std::to_string((t0 - good_sent.begin()->second) / kMs);
    else if (it != good_acked.end() && it->second - t0 > 1000 * kMs) ++slow;
  }
  std::printf("unpaced flood: %lld sent, %lld refused at the writer, %lld applied; good client %zu sent, %lld missing, "
              "%lld slower than 1 s\n",
              flood_sent, flood_failed, static_cast<long long>(flood_acks), good_sent.size(), static_cast<long long>(missing),
              static_cast<long long>(slow));
  EXPECT_LE(missing, 7) << "more than 2 % of the well-behaved client's inputs were not acknowledged, at ms"
                        << missing_at;
  EXPECT_EQ(slow, 0);
  // Held to its bucket (2,000/s per client id after admission) and blocked: a small part applied.
  EXPECT_LT(flood_acks, 2000 * 4 + 200);
  EXPECT_LT(flood_acks * 4, flood_sent + flood_failed);
  if (GetParam() == "dds") {
    EXPECT_GT(flood_failed, 0) << "the blocked writer was never held back";
  }
}

INSTANTIATE_TEST_SUITE_P(Lcm, OverloadTest, ::testing::Values(std::string("lcm")), TransportName);
// Over DDS the flood passes the per-writer limit of the daemon's control reader (DdsBus).
INSTANTIATE_TEST_SUITE_P(Dds, OverloadTest, ::testing::Values(std::string("dds")), TransportName);

}  // namespace
}  // namespace tunesim::testing
