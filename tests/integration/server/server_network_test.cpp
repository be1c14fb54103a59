// The default LCM transport listens to this host only. Two network namespaces made by the test
// (a veth pair, 10.201.N.1 on the daemon's side and 10.201.N.2 on the other "host"): a signed
// STEP request sent as a unicast datagram from the other namespace's address is dropped, the
// same datagram from the daemon's own address is applied; with --allow-remote the other host
// gets through. Skips when namespaces cannot be created (needs root and iproute2).
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "server_fixture.hpp"

namespace tunesim::testing {
namespace {

// Runs cmd (bounded to 20 s unless it puts itself in the background).
std::pair<int, std::string> sh(const std::string& cmd, bool bounded = true) {
  std::string out;
  FILE* p = ::popen(((bounded ? "timeout 20 " : "") + cmd + " 2>&1").c_str(), "r");
  if (!p) return {-1, out};
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int status = ::pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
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
      auto [code, out] = sh(c);
      if (code != 0) {
        error_ = c + ": " + out;
        return;
      }
    }
  }
  ~NamespacePair() {
    sh("ip netns del " + a_);
    sh("ip netns del " + b_);
  }
  const std::string& error() const { return error_; }
  std::string in_a(const std::string& cmd) const { return "ip netns exec " + a_ + " " + cmd; }
  std::string in_b(const std::string& cmd) const { return "ip netns exec " + b_ + " " + cmd; }
  std::string addr_a() const { return net_ + "1"; }

 private:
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
  const std::string cli = bin + "/tunesim --lcm-url '" + url + "' --key-file " + key + " --timeout 1 --json ";
  int64_t next_request_id = 1;

  // Sends a freshly signed STEP of `count` ticks from namespace `where` to the daemon's address.
  auto send_step = [&](bool from_b, int64_t count) {
    tunesim::request_t r{};
    r.client_id = "netns-test";
    r.request_id = next_request_id++;
    r.kind = tunesim::request_t::STEP;
    r.count = count;
    std::vector<uint8_t> bytes = transport::encode_message(r);
    transport::MessageAuth(test_key()).sign(bytes.data(), bytes.size(), transport::realtime_ns());
    const std::string py = "python3 -c 'import socket,sys; s=socket.socket(socket.AF_INET,socket.SOCK_DGRAM); "
                           "s.sendto(bytes.fromhex(sys.argv[1]),(sys.argv[2],int(sys.argv[3])))' " +
                           lcm_datagram_hex(channels::name(channels::kDefaultInstance, channels::kRequest), bytes) + " " + ns.addr_a() + " " +
                           std::to_string(port);
    auto [code, out] = sh(from_b ? ns.in_b(py) : ns.in_a(py));
    EXPECT_EQ(code, 0) << out;
  };
  auto tick = [&]() -> int64_t {
    for (int i = 0; i < 10; ++i) {
      auto [code, out] = sh(ns.in_a(cli + "status"));
      auto j = nlohmann::json::parse(out, nullptr, false);
      if (code == 0 && j.is_object() && j.contains("result")) return j["result"]["tick"].get<int64_t>();
    }
    ADD_FAILURE() << "no status from the daemon in the namespace";
    return -1;
  };

  for (const bool allow_remote : {false, true}) {
    const std::string log = "/tmp/tunesim-server-test-netns-" + std::to_string(allow_remote) + ".log";
    auto [rc, pid_text] = sh(ns.in_a(bin + "/tunesim-server --render false --paused --key-file " + key +
                                     " --lcm-url '" + url + "'" + (allow_remote ? " --allow-remote" : "") + " > " +
                                     log + " 2>&1 & echo $!"),
                             false);
    ASSERT_EQ(rc, 0) << pid_text;
    const pid_t pid = static_cast<pid_t>(std::atol(pid_text.c_str()));
    ASSERT_GT(pid, 0);
    const int64_t t0 = tick();
    ASSERT_EQ(t0, 0);
    send_step(true, 10);  // from the other host
    std::this_thread::sleep_for(300ms);
    const int64_t t1 = tick();
    send_step(false, 7);  // from this host's own network address
    std::this_thread::sleep_for(300ms);
    const int64_t t2 = tick();
    if (allow_remote) {
      EXPECT_EQ(t1, 10) << "with --allow-remote the other host's datagram should arrive";
    } else {
      EXPECT_EQ(t1, 0) << "a datagram from another host reached the daemon";
    }
    EXPECT_EQ(t2, t1 + 7) << "a datagram from this host's address was dropped";
    ::kill(pid, SIGTERM);
    for (int i = 0; i < 100 && ::kill(pid, 0) == 0; ++i) std::this_thread::sleep_for(20ms);
  }
}

}  // namespace
}  // namespace tunesim::testing
