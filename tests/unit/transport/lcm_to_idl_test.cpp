// tunesim-lcm-to-idl on a test schema (tests/unit/transport/data/probe*_t.lcm): LCM constants
// become IDL constants, an IDL keyword used as a field name is escaped, the channel comes from
// the file's header, and Debian's idlc compiles the result into C with the same names. A
// member IDL cannot express as one field (two variable dimensions) is refused by name.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/support/child_process.hpp"

namespace {

namespace fs = std::filesystem;
using tunesim::test::ProcessResult;
using tunesim::test::run_process;
using tunesim::test::RunOptions;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path TempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("tunesim-lcm-to-idl-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

const std::string kData = std::string(TUNESIM_SOURCE_DIR) + "/tests/unit/transport/data/";

TEST(LcmToIdl, ConstantsKeywordsAndNestedTypesCompileWithIdlc) {
  const fs::path dir = TempDir("ok");
  const ProcessResult gen = run_process({TUNESIM_LCM_TO_IDL, "--idl", (dir / "probe.idl").string(), "--cpp",
                                         (dir / "probe_table.cpp").string(), "--c-header", "probe.h",
                                         kData + "probe_t.lcm", kData + "probe_inner_t.lcm"},
                                        60);
  ASSERT_EQ(gen.exit_code, 0) << gen.err << gen.error;
  const std::string idl = slurp(dir / "probe.idl");
  EXPECT_NE(idl.find("module probe {"), std::string::npos) << idl;
  EXPECT_NE(idl.find("const int8 probe_t_MODE_PLAY = 1;"), std::string::npos) << idl;
  EXPECT_NE(idl.find("const int8 probe_t_MODE_PAUSE = 2;"), std::string::npos) << idl;
  EXPECT_NE(idl.find("const long probe_t_OTHER = -2;"), std::string::npos) << idl;
  EXPECT_NE(idl.find("const double probe_t_GAIN = 0.5;"), std::string::npos) << idl;
  EXPECT_NE(idl.find("sequence<string> names;"), std::string::npos) << idl;
  EXPECT_NE(idl.find("double m[2][3];"), std::string::npos) << idl;
  EXPECT_NE(idl.find("sequence<probe::probe_inner_t> inner;"), std::string::npos) << idl;
  EXPECT_NE(idl.find("boolean _in;"), std::string::npos) << idl;
  EXPECT_NE(idl.find("octet data[4];"), std::string::npos) << idl;
  EXPECT_LT(idl.find("struct probe_inner_t"), idl.find("struct probe_t")) << "nested type after its user";
  const std::string table = slurp(dir / "probe_table.cpp");
  EXPECT_NE(table.find("\"probe.probe_t\", \"probe::probe_t\", \"PROBE\""), std::string::npos) << table;
  EXPECT_NE(table.find("\"probe.probe_inner_t\", \"probe::probe_inner_t\", \"\""), std::string::npos) << table;

  RunOptions in_dir;  // idlc writes probe.h and probe.c into its working directory
  in_dir.cwd = dir.string();
  const ProcessResult idlc = run_process({"idlc", "probe.idl"}, in_dir);
  ASSERT_EQ(idlc.exit_code, 0) << idlc.err << idlc.error;
  const std::string header = slurp(dir / "probe.h");
  EXPECT_NE(header.find("#define probe_probe_t_MODE_PLAY 1"), std::string::npos) << header;
  EXPECT_NE(header.find("bool in;"), std::string::npos) << header;  // the escape is IDL's only
  fs::remove_all(dir);
}

TEST(LcmToIdl, RefusesAMemberWithTwoVariableDimensions) {
  const fs::path dir = TempDir("bad");
  fs::copy_file(kData + "bad_t.lcm.txt", dir / "bad_t.lcm");
  const ProcessResult gen = run_process({TUNESIM_LCM_TO_IDL, "--idl", (dir / "bad.idl").string(), (dir / "bad_t.lcm").string()}, 60);
  EXPECT_NE(gen.exit_code, 0) << gen.error;
  EXPECT_EQ(gen.error, "") << "the generator did not start";
  EXPECT_NE(gen.err.find("struct probe.bad_t: member grid"), std::string::npos) << gen.err;
  EXPECT_FALSE(fs::exists(dir / "bad.idl"));
  fs::remove_all(dir);
}

}  // namespace
