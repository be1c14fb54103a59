// The default LCM transport listens to this host only. Two network namespaces made by the test
// (a veth pair, 10.201.N.1 on the daemon's side and 10.201.N.2 on the other "host"): a signed
// STEP request sent as a unicast datagram from the other namespace's address is dropped, the
// same datagram from the daemon's own address is applied; with --allow-remote the other host
// gets through. Skips when namespaces cannot be created (needs root and iproute2).
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "server_fixture.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/wait_until.hpp"

namespace tunesim::testing {
namespace {

using Argv = std::vector<std::string>;

// Runs argv (no shell), bounded to 20 s; the exit status and stdout + stderr.
std::pair<int, std::string> run(const Argv& argv) {
  test::RunOptions o;
  o.timeout = 20s;
  o.merge_stderr = true;
  const test::ProcessResult r = test::run_process(argv, o);
  return {r.exit_code, r.out + r.error};
}

Argv words(const std::string& text) {  // the ip(8) command lines below have no quoting
  Argv out;
  std::istringstream in(text);
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

// Two namespaces joined by a veth pair; removed at destruction.
class NamespacePair {
 public:
  explicit NamespacePair(int n) : n_(n) {
    const std::string id = std::to_string(getpid());
    a_ = "tsauth" + id + "a";
    b_ = "tsauth" + id + "b";
    const std::string va = "tsa" + id, vb = "tsb" + id;
    net_ = "10.201." + std::to_string(n_) + ".";
    const std::string cmds[] = {
        "ip netns add " + a_,
        "ip netns add " + b_,
        "ip link add " + va + " netns " + a_ + " type veth peer name " + vb + " netns " + b_,
        "ip -n " + a_ + " addr add " + net_ + "1/24 dev " + va,
        "ip -n " + b_ + " addr add " + net_ + "2/24 dev " + vb,
        "ip -n " + a_ + " link set " + va + " up",
        "ip -n " + b_ + " link set " + vb + " up",
        "ip -n " + a_ + " link set lo up",
        "ip -n " + a_ + " route add 224.0.0.0/4 dev lo",
    };
    for (const auto& c : cmds) {
      auto [code, out] = run(words(c));
      if (code != 0) {
        error_ = c + ": " + out;
        return;
      }
    }
  }
  ~NamespacePair() {
    run({"ip", "netns", "del", a_});
    run({"ip", "netns", "del", b_});
  }
  const std::string& error() const { return error_; }
  Argv in_a(const Argv& cmd) const { return in(a_, cmd); }
  Argv in_b(const Argv& cmd) const { return in(b_, cmd); }
  std::string addr_a() const { return net_ + "1"; }

 private:
  static Argv in(const std::string& ns, const Argv& cmd) {
    Argv a = {"ip", "netns", "exec", ns};
    a.insert(a.end(), cmd.begin(), cmd.end());
    return a;
  }
  int n_;
  std::string a_, b_, net_, error_;
};

// One LCM datagram (short-message framing: magic "LC02", seqno, channel NUL, payload) as hex.
std::string lcm_datagram_hex(const std::string& channel, const std::vector<uint8_t>& payload) {
  std::vector<uint8_t> d = {0x4c, 0x43, 0x30, 0x32, 0, 0, 0, 0};
  d.insert(d.end(), channel.begin(), channel.end());
  d.push_back(0);
  d.insert(d.end(), payload.begin(), payload.end());
  static const char* hex = "0123456789abcdef";
  std::string s;
  for (uint8_t b : d) {
    s.push_back(hex[b >> 4]);
    s.push_back(hex[b & 15]);
  }
  return s;
}

TEST(NetworkExposure, DefaultTransportDropsDatagramsFromOtherHosts) {
  if (geteuid() != 0) GTEST_SKIP() << "network namespaces need root";
  NamespacePair ns(static_cast<int>(getpid() % 200) + 20);
  if (!ns.error().empty()) GTEST_SKIP() << "cannot create network namespaces: " << ns.error();

  const int port = 7955;
  const std::string url = "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0";
  const std::string bin = TUNESIM_BIN_DIR;
  const std::string key = test_key_file();
  const Argv cli = {bin + "/tunesim", "--lcm-url", url, "--key-file", key, "--timeout", "1", "--json"};
  const int marker_port = port + 1;
  int64_t next_request_id = 1;

  // Sends a freshly signed STEP of `count` ticks from namespace `where` to the daemon's address,
  // then (same socket, same path) an empty datagram to marker_port there.
  auto send_step = [&](bool from_b, int64_t count) {
    tunesim::request_t r{};
    r.client_id = "netns-test";
    r.request_id = next_request_id++;
    r.kind = tunesim::request_t::STEP;
    r.count = count;
    std::vector<uint8_t> bytes = transport::encode_message(r);
    transport::MessageAuth(test_key()).sign(bytes.data(), bytes.size(), transport::realtime_ns());
    const Argv py = {"python3", "-c",
                     "import socket,sys; s=socket.socket(socket.AF_INET,socket.SOCK_DGRAM); "
                     "s.sendto(bytes.fromhex(sys.argv[1]),(sys.argv[2],int(sys.argv[3]))); "
                     "s.sendto(b'',(sys.argv[2],int(sys.argv[4])))",
                     lcm_datagram_hex(channels::name(channels::kDefaultInstance, channels::kRequest), bytes),
                     ns.addr_a(), std::to_string(port), std::to_string(marker_port)};
    auto [code, out] = run(from_b ? ns.in_b(py) : ns.in_a(py));
    EXPECT_EQ(code, 0) << out;
  };
  auto tick = [&]() -> int64_t {
    for (int i = 0; i < 10; ++i) {
      Argv status = cli;
      status.push_back("status");
      auto [code, out] = run(ns.in_a(status));
      auto j = nlohmann::json::parse(out, nullptr, false);
      if (code == 0 && j.is_object() && j.contains("result")) return j["result"]["tick"].get<int64_t>();
    }
    ADD_FAILURE() << "no status from the daemon in the namespace";
    return -1;
  };

  // A STEP of one tick through the real CLI (from this host, after everything sent before it):
  // its reply comes when every STEP queued before it has run, with the tick reached.
  auto tick_after_one_more_step = [&]() -> int64_t {
    const Argv step = {bin + "/tunesim", "--lcm-url", url, "--key-file", key, "--timeout", "5", "--json", "step", "1"};
    auto [code, out] = run(ns.in_a(step));
    auto j = nlohmann::json::parse(out, nullptr, false);
    if (code == 0 && j.is_object() && j.contains("tick")) return j["tick"].get<int64_t>();
    ADD_FAILURE() << "tunesim step 1 failed (" << code << "): " << out;
    return -1;
  };
  // A listener in the daemon's namespace that prints "ready", then "got" on the first datagram
  // to marker_port: proof that what the other host sent before it has reached this host.
  auto start_marker_listener = [&](test::ChildProcess& p, const std::string& out_path) {
    const Argv py = {"python3", "-u", "-c",
                     "import socket,sys; s=socket.socket(socket.AF_INET,socket.SOCK_DGRAM); "
                     "s.bind((sys.argv[1],int(sys.argv[2]))); s.settimeout(10); print('ready'); "
                     "s.recvfrom(16); print('got')",
                     ns.addr_a(), std::to_string(marker_port)};
    std::string err;
    EXPECT_TRUE(p.start(ns.in_a(py), out_path, &err)) << err;
    EXPECT_TRUE(p.wait_for_output("ready", 10s)) << p.output();
  };

  for (const bool allow_remote : {false, true}) {
    const std::string log = "/tmp/tunesim-server-test-netns-" + std::to_string(allow_remote) + ".log";
    Argv daemon = {bin + "/tunesim-server", "--render", "false", "--paused", "--key-file", key, "--lcm-url", url};
    if (allow_remote) daemon.push_back("--allow-remote");
    test::ChildProcess server;
    std::string err;
    ASSERT_TRUE(server.start(ns.in_a(daemon), log, &err)) << err;
    const int64_t t0 = tick();
    ASSERT_EQ(t0, 0);
    // From the other host: the STEP, then the marker. Once the marker has arrived, the STEP has
    // reached this host too (sent first on the same path), so it is in the daemon's receive
    // socket (or was filtered out) before the STEP of 7 below, sent to the same socket after it.
    test::ChildProcess marker;
    start_marker_listener(marker, "/tmp/tunesim-server-test-netns-marker.log");
    send_step(true, 10);
    EXPECT_TRUE(marker.wait_for_output("got", 10s)) << "the other host's datagrams did not arrive: " << marker.output();
    send_step(false, 7);  // from this host's own network address
    const int64_t t3 = tick_after_one_more_step();
    const int64_t t1 = t3 - 8;  // what the other host's STEP added
    if (allow_remote) {
      EXPECT_EQ(t1, 10) << "with --allow-remote the other host's datagram should arrive";
    } else {
      EXPECT_EQ(t1, 0) << "a datagram from another host reached the daemon";
    }
    EXPECT_EQ(t3 % 10, 8) << "tick " << t3 << " after STEPs of (10), 7 and 1: a datagram from this host's address was dropped";
    server.stop(2s);
  }
}

}  // namespace
}  // namespace tunesim::testing
