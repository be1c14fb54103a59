// SAVE and LOAD confined to the daemon's data directory, through the real daemon and real
// files: absolute paths, '..', symlinks at the name and at the temp name, an existing file
// without overwrite, a FIFO and a sparse 2 GiB file are all refused with a clear error; a NUL
// byte inside the name is malformed (counted, not answered); nothing outside the data
// directory changes (a sentinel directory is compared byte for byte); STATE keeps coming while
// every request runs (the sim thread never waits for a file).
// LCM port 7960.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>

#include <nlohmann/json.hpp>

#include "../server/server_fixture.hpp"
#include "files_support.hpp"

namespace tunesim::testing {
namespace {

using R = tunesim::request_t;
using json = nlohmann::json;

class DataDirTest : public ServerTest {
 protected:
  // The generated encoder stops a string at its first NUL, but a hostile sender's bytes need
  // not: encode with a placeholder byte, then put the NUL into the datagram itself. The client's
  // bus signs it as sent (the trailer follows the text, so the NUL stays and the tag is valid):
  // what refuses it is the checked decoder, which rejects a string with a NUL inside as
  // malformed. So it is counted under malformed.REQUEST, never answered, and never reaches
  // SAVE or LOAD (the caller checks no file appeared).
  void FileWithNul(int32_t kind, const std::string& before, const std::string& after) {
    auto r = c().make_request(kind);
    r.text = before + "#" + after;
    std::vector<uint8_t> bytes = transport::encode_message(r);
    const std::string needle = r.text;
    auto it = std::search(bytes.begin(), bytes.end(), needle.begin(), needle.end());
    ASSERT_NE(it, bytes.end());
    *(it + static_cast<long>(before.size())) = 0;
    tunesim::request_t decoded;
    const auto decoded_r = transport::decode_message(bytes.data(), bytes.size(), decoded);
    ASSERT_FALSE(decoded_r.ok());
    const std::string err = decoded_r.message();
    EXPECT_NE(err.find("request_t.text contains a NUL byte at character " + std::to_string(before.size())),
              std::string::npos) << err;

    const auto st0 = c().status();
    ASSERT_TRUE(st0.has_value());
    const size_t replies = c().count(c().replies_);
    ASSERT_EQ(c().bus().publish(c().channel(channels::kRequest), bytes.data(), bytes.size()).message(), "");
    std::optional<tunesim::status_t> st1;
    for (const auto deadline = Clock::now() + 8000ms; Clock::now() < deadline;) {
      st1 = c().status();
      if (st1 && Reason(*st1, "malformed.REQUEST") > Reason(*st0, "malformed.REQUEST")) break;
    }
    ASSERT_TRUE(st1.has_value());
    EXPECT_EQ(Reason(*st1, "malformed.REQUEST"), Reason(*st0, "malformed.REQUEST") + 1);
    EXPECT_EQ(st1->malformed_messages, st0->malformed_messages + 1);
    EXPECT_EQ(st1->rejected_messages, st0->rejected_messages) << "counted malformed, not rejected by auth or value";
    EXPECT_FALSE(c().wait_for<tunesim::reply_t>(
        c().replies_, [&](const tunesim::reply_t& x) { return x.client_id == r.client_id && x.request_id == r.request_id; },
        300ms, replies))
        << "a request with a NUL byte in its text was answered";
  }
  static int64_t Reason(const tunesim::status_t& s, const std::string& name) {
    for (int32_t i = 0; i < s.reason_count; ++i)
      if (s.reasons[static_cast<size_t>(i)] == name) return s.reason_counts[static_cast<size_t>(i)];
    return 0;
  }
  tunesim::reply_t File(int32_t kind, const std::string& name, bool overwrite = false) {
    auto r = c().make_request(kind);
    r.text = name;
    r.overwrite = overwrite;
    return Request(r);
  }
};

TEST_P(DataDirTest, NamesOutsideTheDirectoryLinksAndExistingFilesAreRefusedAndTheSimNeverStalls) {
  TempDir sandbox;
  ASSERT_FALSE(sandbox.path().empty());
  const std::string data = sandbox / "data";  // created by the daemon
  const std::string outside = sandbox / "outside";
  ASSERT_EQ(::mkdir(outside.c_str(), 0755), 0);
  write_bytes(outside + "/secret.tsr", "SENTINEL secret");
  write_bytes(outside + "/victim", "SENTINEL victim");

  Start(260, {"--data-dir", data});  // playing in real time: STATE at 100 Hz
  struct stat st {};
  ASSERT_EQ(::stat(data.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0700u) << "the data directory is created user-only";
  auto in = c().make_input();
  in.value_mask = tunesim::input_t::THROTTLE;
  in.throttle = 0.7;
  c().send_input(in);
  ASSERT_TRUE(c().wait_ack(in.seq));
  ASSERT_TRUE(c().wait_for<tunesim::state_t>(c().states_, [](const auto& s) { return s.tick >= 500; }, 8000ms));

  // Planted inside the data directory by someone else: a link at a name, links at the temp
  // names SAVE could pick (this daemon's pid, the first counters) and at the old NAME.tmp.
  ASSERT_EQ(::symlink("../outside/secret.tsr", (data + "/link.tsr").c_str()), 0);
  const std::string pid = std::to_string(server_->pid());
  for (int i = 0; i < 4; ++i)
    ASSERT_EQ(::symlink("../outside/victim", (data + "/.planted.tsr." + pid + "." + std::to_string(i) + ".tmp").c_str()), 0);
  ASSERT_EQ(::symlink("../outside/victim", (data + "/planted.tsr.tmp").c_str()), 0);
  ASSERT_EQ(::mkfifo((data + "/fifo.tsr").c_str(), 0600), 0);
  {
    const int fd = ::open((data + "/big.tsr").c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::ftruncate(fd, off_t(2) << 30), 0);  // sparse 2 GiB
    ::close(fd);
  }
  const auto outside_before = tree(outside);

  StateWatch watch(c());
  const std::string rule = "file names must be plain names inside the data directory " + data;
  const std::vector<std::string> hostile = {
      outside + "/secret.tsr", "/etc/passwd", "../outside/secret.tsr", "..", ".", "a/../../outside/victim",
      "sub/x.tsr", ".hidden.tsr", ""};
  for (const auto& name : hostile) {
    const int32_t kinds[] = {R::SAVE, R::LOAD};
    for (int32_t kind : kinds) {
      auto rep = File(kind, name, true);
      EXPECT_FALSE(rep.ok) << name;
      if (name.empty()) continue;  // "request_t.text is empty"
      EXPECT_NE(rep.error.find(rule), std::string::npos) << rep.error;
      // Every refused name gets the same rule, whether the path outside exists or not.
      EXPECT_EQ(rep.error.find("No such file"), std::string::npos) << rep.error;
    }
  }
  for (int32_t kind : {int32_t(R::SAVE), int32_t(R::LOAD)}) FileWithNul(kind, "ok.tsr", "/../../outside/victim");
  EXPECT_NE(::access((data + "/ok.tsr").c_str(), F_OK), 0) << "the name was not cut at the NUL";

  auto link_load = File(R::LOAD, "link.tsr");
  EXPECT_FALSE(link_load.ok);
  EXPECT_NE(link_load.error.find("symbolic link"), std::string::npos) << link_load.error;
  auto link_save = File(R::SAVE, "link.tsr");
  EXPECT_FALSE(link_save.ok);
  EXPECT_NE(link_save.error.find("already exists"), std::string::npos) << link_save.error;

  auto fifo = File(R::LOAD, "fifo.tsr");
  EXPECT_FALSE(fifo.ok);
  EXPECT_NE(fifo.error.find("not a regular file"), std::string::npos) << fifo.error;

  const auto t0 = Clock::now();
  auto big = File(R::LOAD, "big.tsr");
  const auto big_ms = std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - t0).count();
  EXPECT_FALSE(big.ok);
  EXPECT_NE(big.error.find("2147483648 bytes, more than the load limit of 268435456 bytes"), std::string::npos) << big.error;
  EXPECT_LT(big_ms, 2000) << "refused from fstat, not after reading 2 GiB";

  // Temp-name links are never followed: SAVE picks another temp name and succeeds.
  auto planted = File(R::SAVE, "planted.tsr");
  ASSERT_TRUE(planted.ok) << planted.error;
  EXPECT_EQ(json::parse(planted.payload_json)["data_dir"], data);
  EXPECT_EQ(::lstat((data + "/planted.tsr").c_str(), &st), 0);
  EXPECT_TRUE(S_ISREG(st.st_mode));
  EXPECT_EQ(read_bytes(data + "/planted.tsr").substr(0, 8), "TUNESIMR");

  // No overwrite unless asked; with overwrite the file is replaced atomically.
  auto first = File(R::SAVE, "run.tsr");
  ASSERT_TRUE(first.ok) << first.error;
  const std::string first_bytes = read_bytes(data + "/run.tsr");
  // The history grows: once 100 more ticks have run, a second save would differ.
  ASSERT_TRUE(c().wait_for<tunesim::state_t>(
      c().states_, [&](const tunesim::state_t& s) { return s.tick > first.tick + 100; }, 5000ms))
      << "the server stopped ticking";
  auto again = File(R::SAVE, "run.tsr");
  EXPECT_FALSE(again.ok);
  EXPECT_NE(again.error.find("already exists in the data directory " + data + " (set overwrite to replace it)"),
            std::string::npos)
      << again.error;
  EXPECT_EQ(read_bytes(data + "/run.tsr"), first_bytes);
  auto replaced = File(R::SAVE, "run.tsr", true);
  ASSERT_TRUE(replaced.ok) << replaced.error;
  EXPECT_NE(read_bytes(data + "/run.tsr"), first_bytes);
  // Overwriting a link replaces the link itself, never the file it points to.
  auto over_link = File(R::SAVE, "link.tsr", true);
  ASSERT_TRUE(over_link.ok) << over_link.error;
  EXPECT_EQ(::lstat((data + "/link.tsr").c_str(), &st), 0);
  EXPECT_TRUE(S_ISREG(st.st_mode));

  auto missing = File(R::LOAD, "missing.tsr");
  EXPECT_FALSE(missing.ok);
  EXPECT_NE(missing.error.find("'missing.tsr': no such file in the data directory " + data), std::string::npos)
      << missing.error;
  auto loaded = File(R::LOAD, "run.tsr");
  ASSERT_TRUE(loaded.ok) << loaded.error;
  EXPECT_EQ(json::parse(loaded.payload_json)["history"]["mode"], "replaying");
  auto play = Simple(R::PLAY);
  ASSERT_TRUE(play.ok);
  const size_t n = c().count(c().states_);
  ASSERT_TRUE(c().wait_for<tunesim::state_t>(c().states_, [](const auto&) { return true; }, 2000ms, n + 20));
  watch.stop();
  EXPECT_LT(watch.longest_gap_ms(), 500) << "STATE stalled while file requests ran";

  EXPECT_EQ(tree(outside), outside_before) << "something outside the data directory changed";
  for (int i = 0; i < 4; ++i) {
    const std::string tmp = data + "/.planted.tsr." + pid + "." + std::to_string(i) + ".tmp";
    EXPECT_EQ(::lstat(tmp.c_str(), &st), 0);
    EXPECT_TRUE(S_ISLNK(st.st_mode)) << tmp;
  }
  EXPECT_TRUE(server_->running());
}

INSTANTIATE_TEST_SUITE_P(Lcm, DataDirTest, ::testing::Values("lcm"), TransportName);

}  // namespace
}  // namespace tunesim::testing
