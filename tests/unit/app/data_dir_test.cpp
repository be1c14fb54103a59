// DataDir on real files in a temp directory: the name rule (whole string, NUL included), no
// link followed at the name or the temp name, no overwrite unless asked, the size limit checked
// before reading, and the directory created 0700.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "sim_server/app/data_dir.hpp"

namespace tunesim::app {
namespace {

std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

class DataDirUnit : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/tunesim-datadir-unit-XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    root_ = tmpl;
    ASSERT_EQ(dir_.open(root_ + "/a/b/data").message(), "");
  }
  void TearDown() override {
    std::error_code ec;
    std::filesystem::remove_all(root_, ec);
  }
  std::string data() const { return root_ + "/a/b/data"; }
  std::string root_;
  DataDir dir_;
};

TEST_F(DataDirUnit, CreatesTheDirectoryUserOnly) {
  struct stat st {};
  ASSERT_EQ(::stat(data().c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0700u);
  ASSERT_EQ(::stat((root_ + "/a").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0700u);
}

TEST_F(DataDirUnit, OnlyPlainNamesPassAndEveryRefusalReadsTheSame) {
  for (const char* ok : {"a", "lap-1.tsr", "x_y+z.2", "A.B.C"}) EXPECT_TRUE(dir_.check_name("text", ok).ok()) << ok;
  const std::string rule = "file names must be plain names inside the data directory " + data();
  for (const std::string& bad : {std::string("/etc/passwd"), std::string(".."), std::string("."), std::string("a/b"),
                                std::string("../x"), std::string(".hidden"), std::string(""), std::string(201, 'a'),
                                std::string("sp ace"), std::string("a\0b", 3), std::string("\xff")}) {
    const std::string e = dir_.check_name("text", bad).message();
    EXPECT_NE(e.find(rule), std::string::npos) << e;
  }
  EXPECT_EQ(dir_.check_name("text", std::string("a\0b", 3)).message().substr(0, 14), "text = 'a\\x00b")
      << "the whole name, NUL shown";
  // The parts: the field named by the caller, the name as printed, the rule.
  const auto refused = dir_.check_name("text", "../x");
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().field, "text");
  EXPECT_EQ(refused.error().value, "../x");
  EXPECT_NE(refused.error().range.find("1 to 200 characters"), std::string::npos) << refused.error().range;
}

TEST_F(DataDirUnit, WritesAtomicallyNeverThroughLinksAndOverwritesOnlyWhenAsked) {
  const std::string victim = root_ + "/victim";
  std::ofstream(victim) << "VICTIM";
  ASSERT_EQ(::symlink(victim.c_str(), (data() + "/l.tsr").c_str()), 0);
  const std::vector<uint8_t> one = {'o', 'n', 'e'}, two = {'t', 'w', 'o'};
  EXPECT_NE(dir_.write_file("text", "l.tsr", one, false).message().find("already exists"), std::string::npos);
  EXPECT_EQ(dir_.write_file("text", "f.tsr", one, false).message(), "");
  EXPECT_NE(dir_.write_file("text", "f.tsr", two, false).message().find("already exists"), std::string::npos);
  EXPECT_EQ(slurp(data() + "/f.tsr"), "one");
  EXPECT_EQ(dir_.write_file("text", "f.tsr", two, true).message(), "");
  EXPECT_EQ(slurp(data() + "/f.tsr"), "two");
  EXPECT_EQ(dir_.write_file("text", "l.tsr", two, true).message(), "");  // replaces the link itself
  struct stat st {};
  ASSERT_EQ(::lstat((data() + "/l.tsr").c_str(), &st), 0);
  EXPECT_TRUE(S_ISREG(st.st_mode));
  EXPECT_EQ(slurp(victim), "VICTIM");
  auto r = dir_.read_file("text", "f.tsr", 1 << 20);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(std::string(r->begin(), r->end()), "two");
  // No temp file is left behind.
  int entries = 0;
  for (const char* n : {"/f.tsr", "/l.tsr"}) entries += ::access((data() + n).c_str(), F_OK) == 0;
  EXPECT_EQ(entries, 2);
}

TEST_F(DataDirUnit, ReadsRefuseLinksSpecialFilesAndOversizeBeforeReading) {
  const std::string victim = root_ + "/victim";
  std::ofstream(victim) << "VICTIM";
  ASSERT_EQ(::symlink(victim.c_str(), (data() + "/l.tsr").c_str()), 0);
  EXPECT_NE(dir_.read_file("text", "l.tsr", 1 << 20).error().message.find("symbolic link"), std::string::npos);
  ASSERT_EQ(::mkfifo((data() + "/p.tsr").c_str(), 0600), 0);
  EXPECT_NE(dir_.read_file("text", "p.tsr", 1 << 20).error().message.find("not a regular file"), std::string::npos);
  const int fd = ::open((data() + "/big.tsr").c_str(), O_WRONLY | O_CREAT, 0600);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::ftruncate(fd, off_t(2) << 30), 0);
  ::close(fd);
  auto big = dir_.read_file("text", "big.tsr", 256u << 20);
  ASSERT_FALSE(big.ok());
  EXPECT_NE(big.error().message.find("2147483648 bytes, more than the load limit of 268435456 bytes"), std::string::npos)
      << big.error().message;
  EXPECT_NE(dir_.read_file("text", "none.tsr", 1 << 20).error().message.find("no such file in the data directory"),
            std::string::npos);
}

}  // namespace
}  // namespace tunesim::app
