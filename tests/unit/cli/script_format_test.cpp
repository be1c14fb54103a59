// The script format: every step kind parses, stamps resolve, and bad lines are rejected with
// file:line and the offending field before anything would be sent.
#include <gtest/gtest.h>

#include <fstream>

#include "clients/cli/script_format.hpp"
#include "tunesim/input_t.hpp"

namespace tunesim::cli {
namespace {

// The script, or nullopt with *err set to the parser's message.
std::optional<Script> parse(const std::string& text, std::string* err) {
  auto r = parse_script(text, "s.tsim");
  if (auto* e = r.if_error()) {
    *err = e->message;
    return std::nullopt;
  }
  return std::move(*r);
}

TEST(ScriptFormat, ParsesEveryStepKind) {
  std::string err;
  auto s = parse(
      "# comment\n"
      "track data/tracks/gym.toml\n"
      "at 0 input throttle=0.5 steer=-0.25 event=shift_up\n"
      "at +100 event reset_car toggle-auto-gearbox\n"
      "at 150 request step 20\n"
      "request mode factor 0.5\n"
      "request tune suspension.damping_factor=0.4 tyre.friction_coefficient=1.0\n"
      "wait ticks 200 timeout 3\n"
      "wait seconds 0.5\n"
      "drive lap timeout 120\n"
      "drive ticks 500\n"
      "summary\n"
      "expect wheels[0].in_contact == true\n"
      "print hello world  \n",
      &err);
  ASSERT_TRUE(s) << err;
  ASSERT_EQ(s->steps.size(), 13u);
  EXPECT_EQ(s->steps[0].kind, StepKind::Track);
  const ScriptStep& in = s->steps[1];
  EXPECT_EQ(in.kind, StepKind::Input);
  EXPECT_EQ(*in.at_tick, 0);
  EXPECT_DOUBLE_EQ(*in.input.throttle, 0.5);
  EXPECT_DOUBLE_EQ(*in.input.steer, -0.25);
  EXPECT_FALSE(in.input.brake.has_value());
  EXPECT_EQ(in.input.mask(), tunesim::input_t::THROTTLE | tunesim::input_t::STEER);
  ASSERT_EQ(in.input.events.size(), 1u);
  EXPECT_EQ(in.input.events[0], 2);
  EXPECT_EQ(*s->steps[2].at_tick, 100);  // +100 after 0
  EXPECT_EQ(s->steps[2].input.events, (std::vector<int8_t>{1, 4}));
  EXPECT_EQ(s->steps[3].request.kind, RequestKind::Step);
  EXPECT_EQ(s->steps[3].request.count, 20);
  EXPECT_EQ(s->steps[4].request.kind, RequestKind::SetRunMode);
  EXPECT_EQ(s->steps[4].request.mode, 1);
  EXPECT_DOUBLE_EQ(s->steps[4].request.factor, 0.5);
  EXPECT_EQ(s->steps[5].request.kind, RequestKind::SetTuningValues);
  EXPECT_EQ(s->steps[5].request.text, "suspension.damping_factor=0.4\ntyre.friction_coefficient=1.0");
  EXPECT_EQ(s->steps[6].ticks, 200);
  EXPECT_DOUBLE_EQ(*s->steps[6].timeout_s, 3.0);
  EXPECT_DOUBLE_EQ(s->steps[7].seconds, 0.5);
  EXPECT_EQ(s->steps[8].kind, StepKind::DriveLap);
  EXPECT_DOUBLE_EQ(*s->steps[8].timeout_s, 120.0);
  EXPECT_EQ(s->steps[9].ticks, 500);
  EXPECT_EQ(s->steps[11].text, "wheels[0].in_contact");
  EXPECT_EQ(s->steps[11].op, CompareOp::Equal);
  EXPECT_DOUBLE_EQ(s->steps[11].value, 1.0);
  EXPECT_EQ(s->steps[12].text, "hello world");
  EXPECT_EQ(s->steps[12].line, 14);
}

struct BadLine {
  const char* text;
  const char* expected;  // substring of the error
};

TEST(ScriptFormat, RejectsBadLinesNamingLineAndField) {
  const BadLine cases[] = {
      {"input throttle=1.5", "s.tsim:1: throttle = 1.5 out of range [0, 1]"},
      {"input steer=nan", "steer = nan is not finite"},
      {"input gas=1", "input field 'gas'"},
      {"input throttle", "not of the form key=value"},
      {"event warp", "event = 'warp' is not one of"},
      {"request step 0", "count = 0 out of range [1, 1000000]"},
      {"request step ten", "count = 'ten' is not an integer"},
      {"request mode factor 0", "factor = 0 out of range [0.01, 100]"},
      {"request mode turbo", "mode = 'turbo'"},
      {"request fly", "request = 'fly'"},
      {"request tune damping", "not of the form key=value"},
      {"request replay 100 50", "to_tick = 50"},
      {"wait ticks -5", "ticks = -5 out of range"},
      {"wait minutes 5", "wait unit = 'minutes'"},
      {"drive home", "'drive' needs"},
      {"expect speed ~ 3", "operator = '~'"},
      {"at 100 input throttle=1\nat 50 input throttle=0", "s.tsim:2: tick = 50 is before the previous"},
      {"at x input throttle=1", "tick = 'x' is not an integer"},
      {"jump 3", "step = 'jump'"},
      {"request tune-file /nonexistent/t.toml", "file = '/nonexistent/t.toml' cannot be read"},
  };
  for (const BadLine& c : cases) {
    std::string err;
    EXPECT_FALSE(parse(c.text, &err).has_value()) << c.text;
    EXPECT_NE(err.find(c.expected), std::string::npos) << c.text << " -> " << err;
  }
}

// A check run lists every bad line at once, each with file:line, and keeps the good ones quiet.
TEST(ScriptFormat, ReportsEveryBadLineNotOnlyTheFirst) {
  std::string err;
  EXPECT_FALSE(parse("input throttle=2\nprint fine\nwait minutes 5\n\njump 3\n", &err).has_value());
  EXPECT_EQ(err,
            "s.tsim:1: throttle = 2 out of range [0, 1]\n"
            "s.tsim:3: wait unit = 'minutes' is not one of ticks, seconds\n"
            "s.tsim:5: step = 'jump' is not one of track, input, event, request, wait, drive, summary, expect, print");
}

TEST(ScriptFormat, ShippedScriptsParse) {
  for (const char* name : {"gym_lap.tsim", "smoke.tsim"}) {
    auto s = load_script(std::string(TUNESIM_SOURCE_DIR) + "/clients/scripts/" + name);
    ASSERT_TRUE(s.ok()) << s.error().message;
    EXPECT_GT(s->steps.size(), 3u);
  }
  auto lap = load_script(std::string(TUNESIM_SOURCE_DIR) + "/clients/scripts/gym_lap.tsim");
  ASSERT_TRUE(lap.ok());
  bool has_drive = false;
  for (const auto& st : lap->steps) has_drive |= st.kind == StepKind::DriveLap;
  EXPECT_TRUE(has_drive);
}

// Names go to the server as typed: it resolves them inside its data directory (and refuses
// paths), so the client must not turn them into absolute paths of its own host.
TEST(RequestWords, SaveAndLoadNamesAreSentAsTypedAndOverwriteIsExplicit) {
  auto r = parse_request_words({"save", "rec.tsr"});
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->kind, RequestKind::Save);
  EXPECT_EQ(r->text, "rec.tsr");
  EXPECT_FALSE(r->overwrite);
  auto o = parse_request_words({"save", "rec.tsr", "--overwrite"});
  ASSERT_TRUE(o.ok()) << o.error().message;
  EXPECT_TRUE(o->overwrite);
  const auto force = parse_request_words({"save", "rec.tsr", "--force"});
  ASSERT_FALSE(force.ok());
  EXPECT_NE(force.error().message.find("--force"), std::string::npos) << force.error().message;
  EXPECT_EQ(force.error().value, "--force");
  EXPECT_FALSE(parse_request_words({"load", "rec.tsr", "--overwrite"}).ok());
}

}  // namespace
}  // namespace tunesim::cli
