// The daemon's frame path on LCM: a publish-only bus (make_publisher_bus) delivers what it
// publishes, large fragmented messages included, to an ordinary bus on the same URL, and opens
// no receive socket of its own; LCM's receive threads run as SCHED_BATCH (they never preempt
// the thread that wakes them) while the thread that created the bus keeps its own policy.
// Own LCM ports 7771-7772.
#include <gtest/gtest.h>

#include <dirent.h>
#include <sched.h>

#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "sim_server/transport/bus_factory.hpp"
#include "sim_server/transport/lcm_bus.hpp"
#include "sim_server/transport/lcm_publisher.hpp"

namespace tunesim::transport {
namespace {

using namespace std::chrono_literals;

// UDP sockets of this network namespace bound to `port` (/proc/net/udp, local port in hex).
int udp_sockets_on_port(int port) {
  std::ifstream f("/proc/net/udp");
  std::string line;
  std::getline(f, line);  // header
  int n = 0;
  while (std::getline(f, line)) {
    std::istringstream in(line);
    std::string slot, local;
    in >> slot >> local;
    const auto colon = local.find(':');
    if (colon != std::string::npos && std::strtol(local.c_str() + colon + 1, nullptr, 16) == port) ++n;
  }
  return n;
}

// Scheduling policy of every thread of this process (field 41 of /proc/self/task/TID/stat).
std::map<int, int> thread_policies() {
  std::map<int, int> out;
  DIR* d = opendir("/proc/self/task");
  while (dirent* e = d ? readdir(d) : nullptr) {
    const int tid = std::atoi(e->d_name);
    if (tid <= 0) continue;
    std::string stat;
    std::getline(std::ifstream("/proc/self/task/" + std::string(e->d_name) + "/stat"), stat);
    std::istringstream fields(stat.substr(stat.rfind(')') + 2));
    std::string f;
    for (int i = 3; i <= 41 && fields >> f; ++i)
      if (i == 41) out[tid] = std::atoi(f.c_str());
  }
  if (d) closedir(d);
  return out;
}

TEST(LcmPublisherBus, DeliversLargeMessagesAndOpensNoReceiveSocket) {
  constexpr int kPort = 7771;
  TransportOptions o;
  o.lcm_url = lcm_url_for_port(kPort);
  auto made_receiver = make_bus(o);
  ASSERT_TRUE(made_receiver.ok()) << made_receiver.error().message;
  std::unique_ptr<Bus> receiver = std::move(*made_receiver);
  const int sockets_before = udp_sockets_on_port(kPort);
  EXPECT_EQ(sockets_before, 1) << "the receiver's socket";
  auto made_publisher = make_publisher_bus(o);
  ASSERT_TRUE(made_publisher.ok()) << made_publisher.error().message;
  std::unique_ptr<Bus> publisher = std::move(*made_publisher);
  ASSERT_TRUE(publisher);
  EXPECT_EQ(udp_sockets_on_port(kPort), sockets_before) << "a publish-only bus must not get a copy of the group's traffic";
  EXPECT_EQ(publisher->subscribe("TUNESIM/t/FRAME", [](const ReceivedMessage&) {}), -1);
  EXPECT_EQ(publisher->start().message(), "");

  std::mutex m;
  std::condition_variable cv;
  std::vector<uint8_t> got;
  ASSERT_GE(receiver->subscribe("TUNESIM/t/FRAME",
                                [&](const ReceivedMessage& msg) {
                                  std::lock_guard<std::mutex> lock(m);
                                  got.assign(msg.data, msg.data + msg.size);
                                  cv.notify_all();
                                }),
            0);
  ASSERT_EQ(receiver->start().message(), "");
  // 200 KB: four LCM fragments, the size of a large PNG frame.
  std::vector<uint8_t> frame(200000);
  for (size_t i = 0; i < frame.size(); ++i) frame[i] = static_cast<uint8_t>(i * 7 + i / 251);
  bool arrived = false;
  for (int i = 0; i < 20 && !arrived; ++i) {
    ASSERT_EQ(publisher->publish("TUNESIM/t/FRAME", frame.data(), frame.size()).message(), "");
    std::unique_lock<std::mutex> lock(m);
    arrived = cv.wait_for(lock, 200ms, [&] { return !got.empty(); });
  }
  ASSERT_TRUE(arrived);
  std::lock_guard<std::mutex> lock(m);
  EXPECT_EQ(got, frame);
}

TEST(LcmPublisherBus, DdsHasNoSeparatePublisher) {
  TransportOptions o;
  o.transport = "dds";
  auto dds = make_publisher_bus(o);
  ASSERT_TRUE(dds.ok()) << dds.error().message;
  EXPECT_EQ(*dds, nullptr);
  o.transport = "smoke";
  auto smoke = make_publisher_bus(o);
  ASSERT_FALSE(smoke.ok());
  EXPECT_NE(smoke.error().message.find("transport = 'smoke'"), std::string::npos) << smoke.error().message;
}

TEST(LcmBusThreads, ReceiveThreadsAreBatchAndTheCreatorKeepsItsPolicy) {
  ASSERT_EQ(sched_getscheduler(0), SCHED_OTHER);
  const std::map<int, int> before = thread_policies();
  TransportOptions o;
  o.lcm_url = lcm_url_for_port(7772);
  auto made = make_bus(o);
  ASSERT_TRUE(made.ok()) << made.error().message;
  std::unique_ptr<Bus> bus = std::move(*made);
  ASSERT_EQ(bus->start().message(), "");
  std::this_thread::sleep_for(50ms);  // the dispatch thread lowers itself as it starts
  int new_threads = 0;
  for (const auto& [tid, policy] : thread_policies()) {
    if (before.count(tid)) continue;
    ++new_threads;
    EXPECT_EQ(policy, SCHED_BATCH) << "thread " << tid;
  }
  EXPECT_GE(new_threads, 2) << "LCM's socket reader and the bus's dispatch thread";
  EXPECT_EQ(sched_getscheduler(0), SCHED_OTHER);
  bus->stop();
}

}  // namespace
}  // namespace tunesim::transport
