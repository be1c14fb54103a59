// Authentication against the real daemon: INPUT / REQUEST without a tag, with a tag made with
// another key, tampered after signing, or replayed are rejected, counted by reason, and change
// nothing (STATE bytes before and after compared, the victim client still works); a spoofed
// input rejected for its values cannot poison the victim's sequence state.
#include <sys/stat.h>
#include <sys/wait.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "server_fixture.hpp"
#include "tests/support/child_process.hpp"

namespace tunesim::testing {
namespace {

using R = tunesim::request_t;

using Argv = std::vector<std::string>;
using Env = std::vector<std::pair<std::string, std::string>>;

// Runs argv (no shell) with env added; the exit status and stdout + stderr.
std::pair<int, std::string> run_command(const Argv& argv, const Env& env = {}) {
  test::RunOptions o;
  o.merge_stderr = true;
  o.env = env;
  const test::ProcessResult r = test::run_process(argv, o);
  return {r.exit_code, r.out + r.error};
}

Argv operator+(Argv a, const Argv& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

std::string read_text(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

transport::AuthKey other_key() {
  transport::AuthKey k;
  k.bytes.fill(0x42);
  return k;
}

// The encoding of a STATE without its auth trailer: what the simulation published.
std::vector<uint8_t> state_bytes(tunesim::state_t s) {
  s.auth_counter = 0;
  for (auto& b : s.auth_tag) b = 0;
  return transport::encode_message(s);
}

template <class T>
std::vector<uint8_t> signed_bytes(const T& msg, const transport::AuthKey& key) {
  std::vector<uint8_t> bytes = transport::encode_message(msg);
  transport::MessageAuth(key).sign(bytes.data(), bytes.size(), transport::realtime_ns());
  return bytes;
}

int64_t reason(const tunesim::status_t& s, const std::string& name) {
  for (int32_t i = 0; i < s.reason_count; ++i)
    if (s.reasons[i] == name) return s.reason_counts[i];
  return 0;
}

class AuthTest : public ServerTest {
 protected:
  // A bus that publishes bytes exactly as given (no signing).
  std::unique_ptr<transport::Bus> RawBus() {
    transport::TransportOptions o = ep_.options();
    o.sign_key.reset();
    auto made = transport::make_bus(o);
    EXPECT_TRUE(made.ok()) << made.error().message;
    if (!made) return nullptr;
    std::unique_ptr<transport::Bus> bus = std::move(*made);
    EXPECT_EQ(bus->start().message(), "");
    return bus;
  }
  // Sends a few copies (DDS may lose the first messages of a new writer).
  void Send(transport::Bus& bus, std::string_view name, const std::vector<uint8_t>& bytes, int copies = 3) {
    for (int i = 0; i < copies; ++i) {
      (void)bus.publish(c().channel(name), bytes.data(), bytes.size());
      std::this_thread::sleep_for(20ms);
    }
  }
  // PAUSE (already paused) publishes one STATE and changes nothing.
  std::optional<tunesim::state_t> PausedState() {
    const size_t n = c().count(c().states_);
    EXPECT_TRUE(Simple(R::PAUSE).ok);
    return c().wait_for<tunesim::state_t>(c().states_, [](const tunesim::state_t&) { return true; }, 3000ms, n);
  }
};

TEST_P(AuthTest, UntaggedWrongKeyTamperedAndReplayedControlChangesNothing) {
  Start(26, {"--paused"});
  auto raw = RawBus();
  ASSERT_TRUE(raw);
  std::this_thread::sleep_for(300ms);  // DDS discovery of the raw writer

  // The victim sets a throttle and steps, so inputs in force are visible in STATE.
  auto in = c().make_input();
  in.value_mask = tunesim::input_t::THROTTLE;
  in.throttle = 0.25;
  c().send_input(in);
  auto first_ack = c().wait_ack(in.seq);
  ASSERT_TRUE(first_ack);
  ASSERT_TRUE(first_ack->ok) << first_ack->error;
  ASSERT_TRUE(Step(5).ok);

  // A correctly signed INPUT and STEP, published once: accepted. Their exact copies come later.
  auto legit_in = c().make_input();
  legit_in.value_mask = tunesim::input_t::THROTTLE;
  legit_in.throttle = 0.25;
  const auto legit_in_bytes = signed_bytes(legit_in, test_key());
  (void)raw->publish(c().channel(channels::kInput), legit_in_bytes.data(), legit_in_bytes.size());
  ASSERT_TRUE(c().wait_ack(legit_in.seq).value_or(tunesim::input_ack_t{}).ok);
  auto legit_step = c().make_request(R::STEP);
  legit_step.count = 1;
  const auto legit_step_bytes = signed_bytes(legit_step, test_key());
  (void)raw->publish(c().channel(channels::kRequest), legit_step_bytes.data(), legit_step_bytes.size());
  ASSERT_TRUE(c().wait_for<tunesim::reply_t>(
      c().replies_, [&](const auto& r) { return r.request_id == legit_step.request_id && r.ok; }, 3000ms));

  const auto before = PausedState();
  ASSERT_TRUE(before);
  const int64_t tuning_before = before->tuning_revision;

  // Forged control with the victim's client id, seq = INT64_MAX and values that would show.
  auto evil_in = c().make_input();
  evil_in.seq = INT64_MAX;
  evil_in.value_mask = tunesim::input_t::THROTTLE | tunesim::input_t::STEER;
  evil_in.throttle = 1.0;
  evil_in.steer = -1.0;
  evil_in.events = {tunesim::input_t::EVENT_RESET_CAR};
  evil_in.event_count = 1;
  Send(*raw, channels::kInput, transport::encode_message(evil_in));           // no tag
  Send(*raw, channels::kInput, signed_bytes(evil_in, other_key()));           // another key
  auto tampered_in = signed_bytes(legit_in, test_key());
  tampered_in[tampered_in.size() / 2] ^= 0x01;                       // changed after signing
  Send(*raw, channels::kInput, tampered_in);
  Send(*raw, channels::kInput, legit_in_bytes);                               // replayed
  auto evil_step = c().make_request(R::STEP);
  evil_step.count = 100;
  Send(*raw, channels::kRequest, transport::encode_message(evil_step));
  auto evil_tune = c().make_request(R::SET_TUNING_VALUES);
  evil_tune.text = "suspension.damping_factor=0.9";
  Send(*raw, channels::kRequest, signed_bytes(evil_tune, other_key()));
  auto evil_play = c().make_request(R::PLAY);
  Send(*raw, channels::kRequest, signed_bytes(evil_play, other_key()));
  Send(*raw, channels::kRequest, legit_step_bytes);                           // replayed
  // A correctly signed input with the victim's id that fails validation (throttle = 5) and
  // carries seq = INT64_MAX: rejected, and its seq must not be recorded.
  auto invalid = c().make_input();
  invalid.seq = INT64_MAX;
  invalid.value_mask = tunesim::input_t::THROTTLE;
  invalid.throttle = 5;
  c().send_input(invalid);
  auto invalid_ack = c().wait_ack(INT64_MAX);
  ASSERT_TRUE(invalid_ack);
  EXPECT_FALSE(invalid_ack->ok);
  EXPECT_NE(invalid_ack->error.find("input_t.throttle"), std::string::npos) << invalid_ack->error;

  // No forged message was answered.
  for (const auto& r : c().snapshot(c().replies_))
    EXPECT_FALSE(r.request_id == evil_step.request_id || r.request_id == evil_tune.request_id ||
                 r.request_id == evil_play.request_id)
        << "forged request " << r.request_id << " was answered";
  for (const auto& a : c().snapshot(c().acks_))
    EXPECT_FALSE(a.seq == INT64_MAX && a.ok) << "forged input was acknowledged";

  const auto after = PausedState();
  ASSERT_TRUE(after);
  EXPECT_EQ(after->tick, before->tick);
  EXPECT_TRUE(after->paused);
  EXPECT_EQ(state_bytes(*after), state_bytes(*before)) << "STATE changed";

  // The victim still works: its next seq is accepted, and a step shows its own values only.
  auto next = c().make_input();
  next.value_mask = tunesim::input_t::STEER;
  next.steer = 0.1;
  c().send_input(next);
  auto ack = c().wait_ack(next.seq);
  ASSERT_TRUE(ack);
  EXPECT_TRUE(ack->ok) << ack->error;
  ASSERT_TRUE(Step(1).ok);
  auto stepped = StateAt(before->tick + 1);
  ASSERT_TRUE(stepped);
  EXPECT_DOUBLE_EQ(stepped->throttle, 0.25);
  EXPECT_DOUBLE_EQ(stepped->steer, 0.1);
  EXPECT_EQ(stepped->tuning_revision, tuning_before);

  auto status = c().status();
  ASSERT_TRUE(status);
  EXPECT_EQ(status->auth_mode, "hmac-sha256");
  EXPECT_GE(reason(*status, "auth.missing_tag"), 2);  // INPUT and REQUEST
  EXPECT_GE(reason(*status, "auth.bad_tag"), 4);      // other key x3, tampered
  EXPECT_GE(reason(*status, "auth.replayed"), 2);     // INPUT and REQUEST copies
  EXPECT_GE(status->dropped_messages, 0);             // a seq gap to INT64_MAX must not wrap it
}

// The replay window lives in the daemon's memory. A correctly signed STEP is captured and
// accepted; the daemon is stopped and started again on the same key; the captured bytes, sent
// again seconds later (well inside the ±30 s window), must change nothing: the paused tick
// stays where it is, and STATUS counts the copies as auth.before_start. Before the fix the new
// daemon had no memory of the counter and stepped 5 ticks again.
TEST_P(AuthTest, MessageCapturedBeforeARestartIsRefusedAfterIt) {
  Start(42, {"--paused"});
  auto raw = RawBus();
  ASSERT_TRUE(raw);
  std::this_thread::sleep_for(300ms);  // DDS discovery of the raw writer
  auto step = c().make_request(R::STEP);
  step.count = 5;
  const auto captured = signed_bytes(step, test_key());
  (void)raw->publish(c().channel(channels::kRequest), captured.data(), captured.size());
  ASSERT_TRUE(c().wait_for<tunesim::reply_t>(
      c().replies_, [&](const auto& r) { return r.request_id == step.request_id && r.ok; }, 3000ms))
      << "the captured STEP was not accepted the first time";

  raw.reset();
  client_.reset();
  server_.reset();  // SIGTERM, waits for the exit
  Start(42, {"--paused"});
  raw = RawBus();
  ASSERT_TRUE(raw);
  std::this_thread::sleep_for(300ms);
  const auto before = PausedState();
  ASSERT_TRUE(before);
  Send(*raw, channels::kRequest, captured);
  std::this_thread::sleep_for(300ms);
  const auto after = PausedState();
  ASSERT_TRUE(after);
  EXPECT_EQ(after->tick, before->tick) << "the STEP captured before the restart ran again";
  auto status = c().status();
  ASSERT_TRUE(status);
  EXPECT_GE(reason(*status, "auth.before_start"), 1);
  // A client of the new daemon is not affected.
  ASSERT_TRUE(Step(1).ok);
  auto stepped = StateAt(before->tick + 1);
  EXPECT_TRUE(stepped);
}

INSTANTIATE_TEST_SUITE_P(Transports, AuthTest, ::testing::Values("lcm", "dds"), TransportName);

// Without authentication the same spoofed, invalid input (victim's id, seq = INT64_MAX) is
// rejected for its values before anything is recorded: the victim is not locked out.
class InsecureTest : public AuthTest {};

TEST_P(InsecureTest, InsecureAcceptsUntaggedSaysSoAndCannotBeSeqPoisoned) {
  const std::string log = "/tmp/tunesim-server-test-insecure.log";
  ep_.transport = GetParam();
  ep_.index = 16;
  server_ = std::make_unique<ServerProcess>(ep_, std::vector<std::string>{"--paused", "--insecure"}, log);
  client_ = std::make_unique<TestClient>(ep_, std::string(channels::kDefaultInstance), /*insecure=*/true);
  ASSERT_TRUE(client_->wait_ready());
  auto raw = RawBus();
  ASSERT_TRUE(raw);
  std::this_thread::sleep_for(300ms);

  auto poison = c().make_input();
  poison.seq = INT64_MAX;
  poison.value_mask = tunesim::input_t::THROTTLE;
  poison.throttle = 5;
  Send(*raw, channels::kInput, transport::encode_message(poison), 1);
  auto ack = c().wait_ack(INT64_MAX);
  ASSERT_TRUE(ack);
  EXPECT_FALSE(ack->ok);

  auto good = c().make_input();  // an untagged, valid input from the victim: accepted
  good.value_mask = tunesim::input_t::THROTTLE;
  good.throttle = 0.5;
  Send(*raw, channels::kInput, transport::encode_message(good), 1);
  auto good_ack = c().wait_ack(good.seq);
  ASSERT_TRUE(good_ack);
  EXPECT_TRUE(good_ack->ok) << good_ack->error;

  auto status = c().status();
  ASSERT_TRUE(status);
  EXPECT_EQ(status->auth_mode, "insecure");
  EXPECT_EQ(reason(*status, "auth.missing_tag"), 0);
  EXPECT_NE(read_text(log).find("--insecure"), std::string::npos) << "no start-up warning in " << log;

  if (GetParam() == "lcm") {
    const Argv cli = {std::string(TUNESIM_BIN_DIR) + "/tunesim", "--lcm-url", ep_.options().lcm_url};
    auto [code, out] = run_command(cli + Argv{"--insecure", "--json", "status"});
    EXPECT_EQ(code, 0) << out;
    EXPECT_NE(out.find("\"auth_mode\": \"insecure\""), std::string::npos) << out;
    // A client that expects a tag refuses the insecure server's replies, saying why.
    auto [code2, out2] = run_command(cli + Argv{"--key-file", test_key_file(), "--timeout", "1", "status"});
    EXPECT_NE(code2, 0) << out2;
    EXPECT_NE(out2.find("has no valid authentication tag"), std::string::npos) << out2;
  }
}

INSTANTIATE_TEST_SUITE_P(Transports, InsecureTest, ::testing::Values("lcm", "dds"), TransportName);

// A forged responder (no server): answers every REQUEST with an ok reply and publishes STATE,
// untagged or tagged with another key. The CLI refuses both and fails with a clear error.
TEST(ForgedServer, CliRefusesRepliesAndStateWithoutAValidTag) {
  Endpoint ep;
  ep.transport = "lcm";
  ep.index = 253;  // LCM port 7953
  for (const bool wrong_key : {false, true}) {
    transport::TransportOptions o = ep.options();
    o.sign_key.reset();
    if (wrong_key) o.sign_key = other_key();
    auto made = transport::make_bus(o);
    ASSERT_TRUE(made.ok()) << made.error().message;
    std::unique_ptr<transport::Bus> bus = std::move(*made);
    transport::Bus* b = bus.get();
    std::atomic<int> answered{0};
    bus->subscribe(channels::name(channels::kDefaultInstance, channels::kRequest), [&, b](const transport::ReceivedMessage& m) {
      tunesim::request_t r;
      if (!transport::decode_message(m, r)) return;
      tunesim::reply_t rep{};
      rep.client_id = r.client_id;
      rep.request_id = r.request_id;
      rep.kind = r.kind;
      rep.ok = true;
      rep.payload_json = "{\"instance\":\"forged\",\"paused\":true}";
      (void)transport::publish_message(*b, channels::name(channels::kDefaultInstance, channels::kReply), rep);
      ++answered;
    });
    ASSERT_EQ(bus->start().message(), "");
    std::atomic<bool> stop{false};
    std::thread states([&] {
      tunesim::state_t s{};
      while (!stop) {
        ++s.tick;
        (void)transport::publish_message(*b, channels::name(channels::kDefaultInstance, channels::kState), s);
        std::this_thread::sleep_for(10ms);
      }
    });
    const Argv cli = {std::string(TUNESIM_BIN_DIR) + "/tunesim", "--lcm-url", o.lcm_url, "--key-file", test_key_file(),
                      "--timeout", "1"};
    for (const Argv& cmd : {Argv{"status"}, Argv{"pause"}, Argv{"watch", "--once"}}) {
      auto [code, out] = run_command(cli + cmd);
      EXPECT_NE(code, 0) << cmd[0] << (wrong_key ? " (other key)" : " (untagged)") << ":\n" << out;
      EXPECT_NE(out.find("has no valid authentication tag: is the server using another key file? (--key-file)"),
                std::string::npos)
          << cmd[0] << ":\n" << out;
      EXPECT_EQ(out.find("forged"), std::string::npos) << out;
    }
    EXPECT_GT(answered.load(), 0) << "the forged responder never saw a request";
    stop = true;
    states.join();
    bus->stop();
  }
}

// Zero configuration on one host: with HOME and XDG_CONFIG_HOME in a fresh directory the daemon
// creates the key (dir 0700, file 0600) and the CLI finds it; a key file that others may read,
// or that is not a regular file, is refused with a clear message.
TEST(ZeroConfig, DaemonCreatesTheKeyAndTheCliFindsIt) {
  char tmpl[] = "/tmp/tunesim-auth-home-XXXXXX";
  ASSERT_NE(mkdtemp(tmpl), nullptr);
  const std::string home = tmpl;
  const Env env = {{"HOME", home}, {"XDG_CONFIG_HOME", home + "/config"}};
  const std::string url = transport::lcm_url_for_port(7954);
  const std::string bin = std::string(TUNESIM_BIN_DIR);
  const std::string log = home + "/server.log";
  test::ChildProcess daemon;
  test::SpawnOptions spawn;
  spawn.stdout_path = spawn.stderr_path = log;
  spawn.env = env;
  std::string err;
  ASSERT_TRUE(daemon.start({bin + "/tunesim-server", "--render", "false", "--paused", "--lcm-url", url}, spawn, &err)) << err;
  int code = -1;
  std::string out;
  for (int i = 0; i < 20 && code != 0; ++i)
    std::tie(code, out) = run_command({bin + "/tunesim", "--lcm-url", url, "--timeout", "0.5", "--json", "status"}, env);
  EXPECT_EQ(code, 0) << out << "\nserver log:\n" << read_text(log);
  EXPECT_NE(out.find("\"auth_mode\": \"hmac-sha256\""), std::string::npos) << out;
  auto [pause_code, pause_out] = run_command({bin + "/tunesim", "--lcm-url", url, "pause"}, env);
  EXPECT_EQ(pause_code, 0) << pause_out;
  daemon.stop(2s);

  const std::string key = home + "/config/tunesim/key";
  struct stat st {};
  ASSERT_EQ(::stat(key.c_str(), &st), 0) << "no key at " << key;
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  ASSERT_EQ(::stat((home + "/config/tunesim").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0700u);
  EXPECT_NE(read_text(log).find("created authentication key " + key), std::string::npos) << read_text(log);

  ::chmod(key.c_str(), 0644);
  auto [bad_code, bad_out] =
      run_command({bin + "/tunesim-server", "--render", "false", "--key-file", key, "--lcm-url", url});
  EXPECT_EQ(bad_code, 1) << bad_out;
  EXPECT_NE(bad_out.find("group or other may read or write it"), std::string::npos) << bad_out;
  EXPECT_NE(bad_out.find("chmod 600"), std::string::npos) << bad_out;
  auto [dir_code, dir_out] =
      run_command({bin + "/tunesim-server", "--render", "false", "--key-file", home, "--lcm-url", url});
  EXPECT_EQ(dir_code, 1) << dir_out;
  EXPECT_NE(dir_out.find("not a regular file"), std::string::npos) << dir_out;
  auto [none_code, none_out] = run_command({bin + "/tunesim", "--key-file", home + "/nothing", "--lcm-url", url, "status"});
  EXPECT_NE(none_code, 0);
  EXPECT_NE(none_out.find("no key file at"), std::string::npos) << none_out;
  std::filesystem::remove_all(home);
}

}  // namespace
}  // namespace tunesim::testing
