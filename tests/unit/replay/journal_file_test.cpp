// The journal file: an existing journal is moved aside (FILE.1, FILE.2 ...) byte for byte and
// never truncated; the first open refuses an existing file and a symlink; the interval sync
// policy fdatasync()s on its own thread.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "sim_server/replay/journal_file.hpp"

namespace tunesim {
namespace {

std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

class JournalFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/tunesim-journal-unit-XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  std::string dir_;
};

TEST_F(JournalFileTest, ExistingJournalsAreMovedAsideNeverReplaced) {
  const std::string j = dir_ + "/run.tsj";
  auto moved = move_existing_journal_aside(j);
  ASSERT_TRUE(moved.ok()) << moved.error().message;
  EXPECT_EQ(*moved, "") << "nothing there, nothing moved";
  std::ofstream(j) << "first";
  moved = move_existing_journal_aside(j);
  ASSERT_TRUE(moved.ok()) << moved.error().message;
  EXPECT_EQ(*moved, j + ".1");
  std::ofstream(j) << "second";
  moved = move_existing_journal_aside(j);
  ASSERT_TRUE(moved.ok()) << moved.error().message;
  EXPECT_EQ(*moved, j + ".2");
  EXPECT_EQ(slurp(j + ".1"), "first");
  EXPECT_EQ(slurp(j + ".2"), "second");
  EXPECT_NE(::access(j.c_str(), F_OK), 0);
}

TEST_F(JournalFileTest, FirstOpenRefusesAnExistingFileOrLinkAndLaterOpensStartOver) {
  const std::string j = dir_ + "/run.tsj";
  std::ofstream(j) << "evidence";
  JournalFile f;
  f.set_sync(JournalSync::Never, 100);
  const Result<void> existing = f.open(j);
  ASSERT_FALSE(existing.ok());
  EXPECT_NE(existing.error().message.find("already exists"), std::string::npos);
  EXPECT_EQ(existing.error().field, "journal");
  EXPECT_EQ(existing.error().value, j);
  EXPECT_EQ(slurp(j), "evidence");
  const std::string link = dir_ + "/link.tsj";
  ASSERT_EQ(::symlink((dir_ + "/elsewhere").c_str(), link.c_str()), 0);
  EXPECT_FALSE(f.open(link).ok());
  EXPECT_NE(::access((dir_ + "/elsewhere").c_str(), F_OK), 0) << "the link target was created";
  const std::string fresh = dir_ + "/fresh.tsj";
  ASSERT_TRUE(f.open(fresh).ok());
  ASSERT_TRUE(f.write({'a', 'b', 'c'}).ok());
  EXPECT_EQ(slurp(fresh), "abc") << "write() hands the bytes to the kernel at once";
  ASSERT_TRUE(f.open(fresh).ok());  // this process's own journal: starts over
  ASSERT_TRUE(f.write({'d'}).ok());
  EXPECT_EQ(slurp(fresh), "d");
}

TEST_F(JournalFileTest, IntervalPolicySyncsInTheBackgroundAndEverySyncsEachWrite) {
  JournalFile interval;
  interval.set_sync(JournalSync::Interval, 5);
  ASSERT_TRUE(interval.open(dir_ + "/i.tsj").ok());
  ASSERT_TRUE(interval.write({1, 2, 3}).ok());
  for (int i = 0; i < 400 && interval.syncs() == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_GE(interval.syncs(), 1u);
  const uint64_t after = interval.syncs();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(interval.syncs(), after) << "nothing new written, nothing synced";
  JournalFile every;
  every.set_sync(JournalSync::Every, 100);
  ASSERT_TRUE(every.open(dir_ + "/e.tsj").ok());
  ASSERT_TRUE(every.write({1}).ok());
  ASSERT_TRUE(every.write({2}).ok());
  EXPECT_EQ(every.syncs(), 2u);
}

}  // namespace
}  // namespace tunesim
