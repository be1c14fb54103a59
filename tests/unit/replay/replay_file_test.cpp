// Replay files across processes: save -> load -> save identical bytes; a file verifies in a
// separate tunesim-replay process; corrupt and truncated files are rejected with the offset
// named; a journal survives kill -9 of the recording process and verifies.
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <chrono>
#include <cstring>
#include <nlohmann/json.hpp>
#include <thread>

#include "replay_test_support.hpp"
#include "sim_server/replay/replay_engine.hpp"
#include "sim_server/replay/replay_file.hpp"

namespace tunesim::test {
namespace {

using json = nlohmann::json;

const std::string& short_file() {
  static const std::string path = [] {
    const std::string p = temp_path("short.tsr");
    Session s;
    EXPECT_TRUE(s.replay.set_recording(true).ok());
    s.drive(6000);
    EXPECT_TRUE(s.replay.save(p).ok());
    return p;
  }();
  return path;
}

std::string load_error(const std::vector<uint8_t>& bytes) {
  auto r = parse_recording(bytes, "test.tsr", Env::get().registry);
  return !r.ok() ? r.error().message : std::string();
}
Error load_failure(const std::vector<uint8_t>& bytes) {
  auto r = parse_recording(bytes, "test.tsr", Env::get().registry);
  return !r.ok() ? r.error() : Error{};
}

TEST(ReplayFile, SaveLoadSaveGivesIdenticalBytes) {
  const auto original = read_bytes(short_file());
  auto lr = read_recording(short_file(), Env::get().registry);
  ASSERT_TRUE(lr.ok());
  EXPECT_TRUE(lr->warnings.empty());
  const std::string again = temp_path("again.tsr");
  const auto bytes = write_recording(again, lr->recording);
  ASSERT_TRUE(bytes.ok()) << bytes.error().message;
  EXPECT_EQ(*bytes, original.size());
  EXPECT_EQ(read_bytes(again), original);
}

TEST(ReplayFile, VerifiesInASeparateProcessWithTheTool) {
  const std::string tool = std::string(TUNESIM_BIN_DIR) + "/tunesim-replay";
  auto [status, out] = run_command({tool, "verify", short_file(), "--json"});
  ASSERT_EQ(status, 0) << out;
  const json j = json::parse(out);
  EXPECT_TRUE(j["ok"].get<bool>());
  EXPECT_EQ(j["ticks_simulated"].get<uint64_t>(), 6000u);
  EXPECT_EQ(j["snapshots_compared"].get<uint64_t>(), 61u);
  EXPECT_TRUE(j["same_build"].get<bool>());

  auto [s2, out2] = run_command({tool, "verify", short_file(), "--json", "--inject-desync", "4321:chassis.position_m.y"});
  EXPECT_EQ(s2, 1) << out2;
  const json d = json::parse(out2);
  EXPECT_FALSE(d["ok"].get<bool>());
  EXPECT_EQ(d["desync"]["first_diverging_tick"].get<uint64_t>(), 4321u);
  EXPECT_EQ(d["desync"]["fields"][0]["component"], "chassis");
  EXPECT_EQ(d["desync"]["fields"][0]["field"], "position_m.y");

  auto [s3, out3] = run_command({tool, "verify", short_file(), "--inject-desync", "5:nope.x"}, true);
  EXPECT_EQ(s3, 2);
  EXPECT_NE(out3.find("'nope' is not a component"), std::string::npos) << out3;
  // A fault after a tick that is not re-simulated would pass silently: it is an error.
  auto [s6, out6] = run_command({tool, "verify", short_file(), "--json", "--inject-desync", "300000:chassis.position_m.y"});
  EXPECT_EQ(s6, 2) << out6;
  EXPECT_NE(json::parse(out6)["error"].get<std::string>().find("inject-desync tick = 300000 is outside the verified ticks: must be in [1, 6000]"),
            std::string::npos) << out6;
  auto [s7, out7] = run_command({tool, "verify", short_file(), "--from", "3000", "--inject-desync", "2999:chassis.position_m.y"}, true);
  EXPECT_EQ(s7, 2) << out7;
  EXPECT_NE(out7.find("must be in [3001, 6000]"), std::string::npos) << out7;
  auto [s4, out4] = run_command({tool, "info", short_file(), "--json"});
  EXPECT_EQ(s4, 0);
  EXPECT_EQ(json::parse(out4)["last_tick"].get<uint64_t>(), 6000u);
  auto [s5, out5] = run_command({tool, "--help"});
  EXPECT_EQ(s5, 0);
  EXPECT_NE(out5.find("verify"), std::string::npos);
}

TEST(ReplayFile, LoadsIntoAnotherServerSessionAndReplays) {
  Session other;
  const auto r = other.replay.load(short_file());
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->bytes, read_bytes(short_file()).size());
  ASSERT_TRUE(other.replay.replay(std::nullopt, std::nullopt).ok());
  EXPECT_EQ(other.run_ticks(7000), 6000u);
  EXPECT_FALSE(other.replay.last_desync().has_value());
  EXPECT_EQ(other.replay.history_info().snapshots_compared, 60u);
}

// short_file() holds ticks [0, 6000] (6000 ticks driven from tick 0).
TEST(ReplayFile, SeekAndVerifyOutsideTheHistoryNameTickAndRange) {
  auto lr = read_recording(short_file(), Env::get().registry);
  ASSERT_TRUE(lr.ok()) << lr.error().message;
  World w{};
  const Result<void> sought = seek(Env::get().registry, Env::get().track, lr->recording, 6001, w);
  ASSERT_FALSE(sought.ok());
  EXPECT_EQ(sought.error().message, "tick: 6001 outside history [0, 6000]");
  EXPECT_EQ(sought.error().field, "tick");
  EXPECT_EQ(sought.error().value, "6001");
  EXPECT_EQ(sought.error().range, "[0, 6000]");
  VerifyOptions opt;
  opt.from_tick = 7000;
  const auto verified = verify_recording(Env::get().registry, Env::get().track, lr->recording, opt);
  ASSERT_FALSE(verified.ok());
  EXPECT_EQ(verified.error().message, "from_tick: 7000 outside history [0, 6000]");
  EXPECT_EQ(verified.error().field, "from_tick");
  EXPECT_EQ(verified.error().range, "[0, 6000]");
  ASSERT_TRUE(seek(Env::get().registry, Env::get().track, lr->recording, 6000, w).ok());
  EXPECT_EQ(w.tick, 6000u);
}

TEST(ReplayFile, CorruptFilesAreRejectedNamingTheOffset) {
  const auto good = read_bytes(short_file());
  ASSERT_GT(good.size(), 1000u);
  EXPECT_NE(load_error({}).find("offset 0: file is 0 bytes"), std::string::npos);
  auto bad_magic = good;
  bad_magic[0] = 'X';
  EXPECT_NE(load_error(bad_magic).find("offset 0: not a tunesim replay file"), std::string::npos);
  auto bad_version = good;
  bad_version[8] = 99;
  EXPECT_NE(load_error(bad_version).find("offset 8: format_version 99"), std::string::npos);
  // A flipped byte deep inside: the CRC of the chunk that holds it fails, at that chunk's offset.
  auto flipped = good;
  flipped[good.size() / 2] ^= 0x40;
  const std::string e1 = load_error(flipped);
  EXPECT_NE(e1.find("CRC mismatch"), std::string::npos) << e1;
  EXPECT_NE(e1.find("offset "), std::string::npos) << e1;
  // Truncated saved files (no END chunk): in the middle of a chunk and at a chunk boundary.
  std::vector<uint8_t> cut(good.begin(), good.begin() + good.size() * 2 / 3);
  const std::string e2 = load_error(cut);
  EXPECT_NE(e2.find("truncated chunk"), std::string::npos) << e2;
  std::vector<uint8_t> no_end(good.begin(), good.end() - 28);  // END: 12 + 16 bytes
  const std::string e3 = load_error(no_end);
  EXPECT_NE(e3.find("without its END chunk"), std::string::npos) << e3;
  EXPECT_NE(e3.find("offset " + std::to_string(no_end.size())), std::string::npos) << e3;
  // Garbage appended after END.
  auto trailing = good;
  trailing.insert(trailing.end(), {1, 2, 3});
  EXPECT_NE(load_error(trailing).find("data after the END chunk"), std::string::npos);
  // Unknown chunk type with a valid CRC, right after the file start.
  std::vector<uint8_t> unknown(good.begin(), good.begin() + 12);
  std::vector<uint8_t> payload = {1, 2, 3, 4};
  append_chunk(chunk_type("HEAD"), payload, unknown);
  const std::string e4 = load_error(unknown);
  EXPECT_NE(e4.find("offset 21: head.tick_dt_s"), std::string::npos) << e4;  // payload at 12 + 8, after head.journal
  // 4 payload bytes: head.journal takes 1, the 8-byte head.tick_dt_s finds 3.
  const Error f4 = load_failure(unknown);
  EXPECT_EQ(f4.field, "head.tick_dt_s");
  EXPECT_EQ(f4.value, "3 bytes left");
  EXPECT_EQ(f4.range, "at least 8 bytes");
  std::vector<uint8_t> unknown2(good.begin(), good.begin() + 12);
  append_chunk(chunk_type("ZZZZ"), payload, unknown2);
  EXPECT_NE(load_error(unknown2).find("offset 12: first chunk is ZZZZ, expected HEAD"), std::string::npos);
  // Missing file.
  auto missing = read_recording(temp_path("does_not_exist.tsr"), Env::get().registry);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("cannot open"), std::string::npos);
  // The server rejects it too, and stays usable.
  const std::string corrupt = temp_path("corrupt.tsr");
  write_bytes(corrupt, flipped);
  Session s;
  const auto r = s.replay.load(corrupt);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("CRC mismatch"), std::string::npos) << r.error().message;
  EXPECT_EQ(s.replay.mode(), ReplayMode::Live);
  // And the tool exits 2 with the message.
  auto [status, out] = run_command({std::string(TUNESIM_BIN_DIR) + "/tunesim-replay", "verify", corrupt}, true);
  EXPECT_EQ(status, 2);
  EXPECT_NE(out.find("CRC mismatch"), std::string::npos) << out;
}

TEST(Journal, SurvivesKillMinus9OfTheRecordingProcess) {
  const std::string journal = temp_path("journal.tsj");
  ::unlink(journal.c_str());
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // The recording process: records forever (1 ms of clock per tick, journal flushed every
    // 50 ms of that clock) until killed.
    ReplayConfig cfg = default_config();
    cfg.journal_path = journal;
    Session s(cfg);
    if (!s.replay.set_recording(true).ok()) ::_exit(3);
    for (;;) s.drive(1);
  }
  // Wait until the journal holds a few seconds of driving, then kill -9 mid-recording.
  struct stat st{};
  for (int i = 0; i < 3000; ++i) {
    if (::stat(journal.c_str(), &st) == 0 && st.st_size > 200000) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(::kill(child, SIGKILL), 0);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  ASSERT_GT(st.st_size, 200000);

  auto lr = read_recording(journal, Env::get().registry);
  ASSERT_TRUE(lr.ok()) << lr.error().message;
  const auto& loaded = *lr;
  EXPECT_TRUE(loaded.recording.header.journal);
  EXPECT_GT(loaded.recording.history.last_tick(), 1000u);
  EXPECT_FALSE(loaded.warnings.empty());  // no END chunk
  const auto verified = verify_recording(Env::get().registry, Env::get().track, loaded.recording, {});
  ASSERT_TRUE(verified.ok()) << verified.error().message;
  const VerifyResult& r = *verified;
  EXPECT_TRUE(r.matched()) << r.desync->summary();
  EXPECT_EQ(r.ticks_simulated, loaded.recording.history.last_tick());
  // The other process's journal also verifies with the tool.
  auto [code, out] = run_command({std::string(TUNESIM_BIN_DIR) + "/tunesim-replay", "verify", journal, "--json"});
  EXPECT_EQ(code, 0) << out;
}

TEST(Journal, TakeoverAndClearAreReflectedInTheJournal) {
  const std::string journal = temp_path("journal2.tsj");
  ReplayConfig cfg = default_config();
  cfg.journal_path = journal;
  Session s(cfg);
  ASSERT_TRUE(s.replay.set_recording(true).ok());
  s.drive(3000);
  ASSERT_TRUE(s.replay.replay(1000, 1500).ok());
  s.run_ticks(1000);
  ASSERT_TRUE(s.replay.takeover().ok());
  s.loop.play();
  s.drive(700);
  s.replay.flush_journal();
  auto lr = read_recording(journal, Env::get().registry);
  ASSERT_TRUE(lr.ok()) << lr.error().message;
  const auto& rec = lr->recording;
  EXPECT_EQ(rec.history.last_tick(), 2200u);
  const auto verified = verify_recording(Env::get().registry, Env::get().track, rec, {});
  ASSERT_TRUE(verified.ok()) << verified.error().message;
  EXPECT_TRUE(verified->matched()) << verified->desync->summary();
  // A partial chunk at the end of a journal (a torn write) is ignored with a warning.
  auto bytes = read_bytes(journal);
  bytes.insert(bytes.end(), {'T', 'I', 'C', 'K', 200, 0, 0, 0, 1, 2});
  auto torn = parse_recording(bytes, "torn.tsj", Env::get().registry);
  ASSERT_TRUE(torn.ok());
  EXPECT_NE(torn->warnings[0].find("partial chunk"), std::string::npos);
}

}  // namespace
}  // namespace tunesim::test

namespace tunesim::test {
namespace {

// Rewrites the CRC of every chunk so that payload corruption gets past the CRC check and
// reaches the field parsers.
void fix_chunk_crcs(std::vector<uint8_t>& b) {
  size_t off = 12;
  while (off + 12 <= b.size()) {
    uint32_t len;
    std::memcpy(&len, b.data() + off + 4, 4);
    if (off + 12 + uint64_t(len) > b.size()) break;
    const uint32_t crc = static_cast<uint32_t>(::crc32_z(0, b.data() + off, size_t(len) + 8));
    std::memcpy(b.data() + off + 8 + len, &crc, 4);
    off += 12 + len;
  }
}

TEST(ReplayFile, CorruptPayloadsWithValidCrcsNeverCrash) {
  const auto good = read_bytes(short_file());
  uint64_t x = 99;
  int rejected = 0, loaded = 0;
  for (int i = 0; i < 400; ++i) {
    x = x * 6364136223846793005ull + 1442695040888963407ull;
    auto b = good;
    // Mostly in the header and chunk framing, where lengths and counts live.
    const size_t pos = 12 + (i % 2 ? (x >> 20) % 2000 : (x >> 20) % (good.size() - 12));
    b[pos] ^= uint8_t(1u << ((x >> 8) % 8));
    fix_chunk_crcs(b);
    auto r = parse_recording(b, "fuzz.tsr", Env::get().registry);
    if (!r.ok()) {
      ++rejected;
      EXPECT_NE(r.error().message.find("offset "), std::string::npos)
          << r.error().message;
      continue;
    }
    ++loaded;
    VerifyOptions opt;
    opt.to_tick = std::min<uint64_t>(r->recording.history.last_tick(), 300);
    (void)verify_recording(Env::get().registry, Env::get().track, r->recording, opt);
  }
  EXPECT_GT(rejected, 20);  // flips inside state images load (they are just other values)
  EXPECT_EQ(rejected + loaded, 400);
}

}  // namespace
}  // namespace tunesim::test

namespace tunesim::test {
namespace {

TEST(ReplayFile, DifferentBuildWarnsAndStillVerifies) {
  auto lr = read_recording(short_file(), Env::get().registry);
  ASSERT_TRUE(lr.ok());
  Recording& rec = lr->recording;
  rec.header.build_fingerprint = "Clang 99.0; Debug -O0; rev 000000000000";
  const std::string other = temp_path("other_build.tsr");
  ASSERT_TRUE(write_recording(other, rec).ok());
  auto again = read_recording(other, Env::get().registry);
  ASSERT_TRUE(again.ok());
  const auto& warnings = again->warnings;
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("different build: 'Clang 99.0; Debug -O0; rev 000000000000'"), std::string::npos) << warnings[0];
  const auto verified = verify_recording(Env::get().registry, Env::get().track, again->recording, {});
  ASSERT_TRUE(verified.ok()) << verified.error().message;
  EXPECT_TRUE(verified->matched()) << verified->desync->summary();
  // The server loads it with the warning in its outcome.
  Session s;
  const auto r = s.replay.load(other);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_NE(r->warning.find("different build"), std::string::npos);
  // The tool prints it and still exits 0.
  auto [code, out] = run_command({std::string(TUNESIM_BIN_DIR) + "/tunesim-replay", "verify", other}, true);
  EXPECT_EQ(code, 0) << out;
  EXPECT_NE(out.find("warning: file written by a different build"), std::string::npos) << out;
  EXPECT_NE(out.find("OK: 6000 ticks"), std::string::npos) << out;
}

}  // namespace
}  // namespace tunesim::test
