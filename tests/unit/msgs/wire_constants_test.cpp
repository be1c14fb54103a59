// The schemas' constants are the one home of every wire enum and limit: the comments of
// msgs/*.lcm state the same numbers, the dependency-free header (tunesim/wire_constants.hpp,
// used by core) agrees with lcm-gen's types, and the run mode's name table covers MODE_*.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <sstream>
#include <string>

#include <tunesim/frame_request_t.hpp>
#include <tunesim/input_t.hpp>
#include <tunesim/request_t.hpp>
#include <tunesim/wire_constants.hpp>

#include "msgs/lcm_schema.hpp"
#include "msgs/run_modes.hpp"

namespace tunesim::msgs {
namespace {

std::string schema_text(const std::string& file) {
  std::ifstream f(std::string(TUNESIM_SOURCE_DIR) + "/msgs/" + file);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Shortest text of a limit as a person writes it in a comment: 0.01, 100, 1000000.
std::string text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

const LcmMember* member(const std::string& type, const std::string& name) {
  const LcmStruct* st = tunesim_schema().find(type);
  if (!st) return nullptr;
  for (const LcmMember& m : st->members)
    if (m.name == name) return &m;
  return nullptr;
}

TEST(WireConstants, RequestCommentsStateTheConstants) {
  using R = tunesim::request_t;
  const std::string lcm = schema_text("request_t.lcm");
  ASSERT_FALSE(lcm.empty());
  const std::string count = "STEP            count in [1, " + std::to_string(R::MAX_STEP_COUNT) + "]";
  EXPECT_NE(lcm.find(count), std::string::npos) << "request_t.lcm should say: " << count;
  const std::string factor = "factor in [" + text(R::MIN_SPEED_FACTOR) + ", " + text(R::MAX_SPEED_FACTOR) + "] for mode 1";
  EXPECT_NE(lcm.find(factor), std::string::npos) << "request_t.lcm should say: " << factor;
  const std::string modes = "mode (" + std::to_string(R::MODE_REALTIME) + " realtime, " + std::to_string(R::MODE_FACTOR) +
                            " factor, " + std::to_string(R::MODE_MAX) + " max)";
  EXPECT_NE(lcm.find(modes), std::string::npos) << "request_t.lcm should say: " << modes;
  const std::string text_limit = "at most " + std::to_string(R::MAX_TEXT_BYTES) + " bytes";
  EXPECT_NE(lcm.find(text_limit), std::string::npos) << "request_t.text should say: " << text_limit;
}

TEST(WireConstants, MemberLimitsTheDecoderEnforcesAreTheConstants) {
  // The checked decoder takes array and string limits from the member comments
  // ("[0, 16]", "1..64 chars"); they must be the constants the validators use.
  const LcmMember* events = member("input_t", "event_count");
  ASSERT_NE(events, nullptr);
  EXPECT_EQ(events->max_value, tunesim::input_t::MAX_EVENTS);
  for (const char* type : {"input_t", "request_t", "frame_request_t"}) {
    const LcmMember* id = member(type, "client_id");
    ASSERT_NE(id, nullptr) << type;
    EXPECT_EQ(id->max_value, tunesim::request_t::MAX_CLIENT_ID_CHARS) << type << ".client_id";
  }
  const std::string input = schema_text("input_t.lcm");
  EXPECT_NE(input.find("each in [" + std::to_string(tunesim::input_t::EVENT_RESET_CAR) + ", " +
                       std::to_string(tunesim::input_t::EVENT_TOGGLE_AUTO_GEARBOX) + "]"),
            std::string::npos);
  using F = tunesim::frame_request_t;
  const std::string frame = schema_text("frame_request_t.lcm");
  EXPECT_NE(frame.find("width;          // [" + std::to_string(F::MIN_WIDTH) + ", " + std::to_string(F::MAX_WIDTH) + "]"),
            std::string::npos);
  EXPECT_NE(frame.find("height;         // [" + std::to_string(F::MIN_HEIGHT) + ", " + std::to_string(F::MAX_HEIGHT) + "]"),
            std::string::npos);
}

TEST(WireConstants, DependencyFreeHeaderAgreesWithLcmGen) {
  static_assert(wire::request_t::MODE_REALTIME == tunesim::request_t::MODE_REALTIME);
  static_assert(wire::request_t::MODE_FACTOR == tunesim::request_t::MODE_FACTOR);
  static_assert(wire::request_t::MODE_MAX == tunesim::request_t::MODE_MAX);
  static_assert(wire::request_t::RUN_MANOEUVRE == tunesim::request_t::RUN_MANOEUVRE);
  static_assert(wire::request_t::MAX_STEP_COUNT == tunesim::request_t::MAX_STEP_COUNT);
  static_assert(wire::input_t::EVENT_TOGGLE_AUTO_GEARBOX == tunesim::input_t::EVENT_TOGGLE_AUTO_GEARBOX);
  EXPECT_EQ(wire::request_t::MIN_SPEED_FACTOR, tunesim::request_t::MIN_SPEED_FACTOR);
  EXPECT_EQ(wire::request_t::MAX_SPEED_FACTOR, tunesim::request_t::MAX_SPEED_FACTOR);
  // Every constant the run-time schema model reads from the .lcm text is in the generated
  // header with the same value, and the header has no other.
  size_t n = 0;
  for (const auto& [full_name, st] : tunesim_schema().structs())
    for (const LcmConstant& c : st.constants) {
      ++n;
      const wire::Constant* found = nullptr;
      for (const wire::Constant& w : wire::kConstants)
        if (st.name == w.type && c.name == w.name) found = &w;
      ASSERT_NE(found, nullptr) << st.name << "." << c.name << " is missing from tunesim/wire_constants.hpp";
      EXPECT_EQ(found->value, std::stod(c.value)) << st.name << "." << c.name;
    }
  EXPECT_EQ(n, std::size(wire::kConstants));
  EXPECT_GE(n, 40u);
}

TEST(WireConstants, RunModeNamesCoverEveryMode) {
  using R = tunesim::request_t;
  EXPECT_EQ(run_mode_name(R::MODE_REALTIME), "realtime");
  EXPECT_EQ(run_mode_name(R::MODE_FACTOR), "factor");
  EXPECT_EQ(run_mode_name(R::MODE_MAX), "max");
  EXPECT_EQ(run_mode_name(3), "?");
  EXPECT_EQ(run_mode_name(-1), "?");
  for (int32_t m : std::initializer_list<int32_t>{R::MODE_REALTIME, R::MODE_FACTOR, R::MODE_MAX}) EXPECT_EQ(run_mode_from_name(run_mode_name(m)), m);
  EXPECT_FALSE(run_mode_from_name("fast").has_value());
  EXPECT_FALSE(run_mode_from_name("").has_value());
}

}  // namespace
}  // namespace tunesim::msgs
