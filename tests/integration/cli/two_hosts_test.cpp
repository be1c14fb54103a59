// The daemon and the CLI on two hosts: network namespaces joined by a veth pair (addresses of
// TEST-NET-1, 192.0.2.0/24, which nothing routes), created and removed by the test. Over LCM
// (ttl=1, --allow-remote) and over DDS (--dds-interface): status, an acknowledged input, an exact
// step and a frame from the other host with a copy of the key; a client with another key is
// refused (its requests time out) and the server counts the rejects.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "tests/support/child_process.hpp"
#include "tests/support/test_key.hpp"

namespace tunesim::test {
namespace {

using nlohmann::json;

const std::string kBin = TUNESIM_BIN_DIR;
const std::string kSrc = TUNESIM_SOURCE_DIR;

// Runs `ip <args>` (words without spaces or quotes; no shell); true when it exits 0.
bool ip(const std::string& args) { return run_process(split_words("/usr/sbin/ip " + args), 30).ok(); }

class TwoHostsTest : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    const std::string id = std::to_string(::getpid());
    server_ns_ = "tunesim-srv-" + id;
    client_ns_ = "tunesim-cli-" + id;
    const std::string va = "tsv" + id.substr(id.size() > 8 ? id.size() - 8 : 0) + "a";
    const std::string vb = va.substr(0, va.size() - 1) + "b";
    ASSERT_TRUE(ip("netns add " + server_ns_)) << "needs root (ip netns add)";
    ASSERT_TRUE(ip("netns add " + client_ns_));
    ASSERT_TRUE(ip("link add " + va + " type veth peer name " + vb));
    ASSERT_TRUE(ip("link set " + va + " netns " + server_ns_) && ip("link set " + vb + " netns " + client_ns_));
    for (const auto& [ns, dev, addr] : {std::tuple{server_ns_, va, kServerAddress}, std::tuple{client_ns_, vb, kClientAddress}}) {
      ASSERT_TRUE(ip("-n " + ns + " addr add " + addr + "/24 dev " + dev));
      ASSERT_TRUE(ip("-n " + ns + " link set lo up") && ip("-n " + ns + " link set " + dev + " up"));
      ASSERT_TRUE(ip("-n " + ns + " route add 224.0.0.0/4 dev " + dev));  // LCM's multicast group
    }
    // The client host's copy of the server's key, and a key of some other installation.
    key_copy_ = "/tmp/tunesim-two-hosts-" + id + ".key";
    other_key_ = "/tmp/tunesim-two-hosts-" + id + "-other.key";
    std::filesystem::copy_file(tunesim::testing::test_key_file(), key_copy_,
                               std::filesystem::copy_options::overwrite_existing);
    std::ofstream(other_key_) << std::string(64, '7') << "\n";
    std::filesystem::permissions(key_copy_, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write,
                                 std::filesystem::perm_options::replace);
    std::filesystem::permissions(other_key_, std::filesystem::perms::owner_read | std::filesystem::perms::owner_write,
                                 std::filesystem::perm_options::replace);
  }
  void TearDown() override {
    server_.stop();
    ip("netns del " + server_ns_);  // removes the veth pair with it
    ip("netns del " + client_ns_);
    std::filesystem::remove(key_copy_);
    std::filesystem::remove(other_key_);
  }

  std::vector<std::string> transport_args(const std::string& address) const {
    if (GetParam() == "dds") return {"--transport", "dds", "--dds-interface", address};
    return {"--lcm-url", "udpm://239.255.76.67:7667?ttl=1", "--allow-remote"};
  }
  void start_server() {
    std::vector<std::string> argv{"ip", "netns", "exec", server_ns_, kBin + "/tunesim-server"};
    for (const auto& a : transport_args(kServerAddress)) argv.push_back(a);
    for (const std::string& a : std::vector<std::string>{"--key-file", tunesim::testing::test_key_file(), "--render",
                                                         "true", "--track", kSrc + "/data/tracks/gym.toml"})
      argv.push_back(a);
    argv[0] = "/usr/sbin/ip";
    log_ = "/tmp/tunesim-two-hosts-server-" + GetParam() + ".log";
    std::string err;
    ASSERT_TRUE(server_.start(argv, log_, &err)) << err;
  }
  ProcessResult cli_on_client_host(const std::vector<std::string>& args, const std::string& key, double timeout_s = 30) {
    std::vector<std::string> argv{"/usr/sbin/ip", "netns", "exec", client_ns_, kBin + "/tunesim"};
    for (const auto& a : transport_args(kClientAddress)) argv.push_back(a);
    argv.push_back("--key-file");
    argv.push_back(key);
    for (const auto& a : args) argv.push_back(a);
    return run_process(argv, timeout_s);
  }

  static constexpr const char* kServerAddress = "192.0.2.1";
  static constexpr const char* kClientAddress = "192.0.2.2";
  std::string server_ns_, client_ns_, key_copy_, other_key_, log_;
  ChildProcess server_;
};

TEST_P(TwoHostsTest, ClientOnAnotherHostControlsTheDaemonWithACopyOfTheKey) {
  start_server();
  ProcessResult status;
  for (int i = 0; i < 20; ++i) {  // the daemon's start and (DDS) discovery
    status = cli_on_client_host({"--json", "--timeout", "1", "status"}, key_copy_);
    if (status.exit_code == 0) break;
  }
  ASSERT_EQ(status.exit_code, 0) << status.err << "\nserver log:\n" << read_text_file(log_);
  EXPECT_EQ(json::parse(status.out)["result"]["auth_mode"], "hmac-sha256");

  ProcessResult input = cli_on_client_host({"--json", "input", "--throttle", "0.3"}, key_copy_);
  ASSERT_EQ(input.exit_code, 0) << input.err;
  EXPECT_TRUE(json::parse(input.out)["ok"].get<bool>()) << input.out;

  ProcessResult step = cli_on_client_host({"--json", "step", "25"}, key_copy_);
  ASSERT_EQ(step.exit_code, 0) << step.err;
  const json s = json::parse(step.out)["result"];
  EXPECT_EQ(s["to_tick"].get<int64_t>() - s["from_tick"].get<int64_t>(), 25) << step.out;

  const std::string png = "/tmp/tunesim-two-hosts-" + GetParam() + ".png";
  ProcessResult frame = cli_on_client_host({"--json", "--timeout", "20", "frame", "-o", png, "--size", "160x90"}, key_copy_, 60);
  ASSERT_EQ(frame.exit_code, 0) << frame.err;
  EXPECT_EQ(read_text_file(png).substr(1, 3), "PNG");
  std::filesystem::remove(png);

  // Another installation's key: nothing it sends is accepted, so its request is never answered.
  ProcessResult forged = cli_on_client_host({"--timeout", "1", "play"}, other_key_);
  EXPECT_EQ(forged.exit_code, 3) << "timeout expected; got: " << forged.err;
  ProcessResult after = cli_on_client_host({"--json", "status"}, key_copy_);
  ASSERT_EQ(after.exit_code, 0) << after.err;
  const json a = json::parse(after.out)["result"];
  EXPECT_EQ(a["paused"].get<int>(), 1) << "still paused by the step: the forged play changed nothing";
  int64_t auth_rejects = 0;
  for (const auto& [reason, n] : a["dropped_by_reason"].items())
    if (reason.rfind("auth.", 0) == 0) auth_rejects += n.get<int64_t>();
  EXPECT_GT(auth_rejects, 0) << a["dropped_by_reason"].dump();
}

INSTANTIATE_TEST_SUITE_P(Transports, TwoHostsTest, ::testing::Values("lcm", "dds"),
                         [](const auto& p) { return p.param; });

}  // namespace
}  // namespace tunesim::test
