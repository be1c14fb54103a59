// The manoeuvre loader: every shipped file loads; each bad input is refused with file:line, the
// key, the value and the allowed range; inputs over time step and ramp as documented.
#include <cstring>
#include <filesystem>

#include "sim_server/config/manoeuvre_file.hpp"
#include "sim_server/study/metric_names.hpp"
#include "tests/unit/study/study_test_support.hpp"

namespace tunesim {
namespace {

const char* kValid = R"(name = "t"
track = "flat"
metrics = ["duration_s"]
[stop]
duration_s = 1.0
)";

std::string error_of(const std::string& text) {
  auto r = parse_manoeuvre_toml(text, "m.toml", std::string(TUNESIM_SOURCE_DIR) + "/data/manoeuvres");
  if (auto* e = r.if_error()) return e->message;
  return "";
}

TEST(ManoeuvreFile, EveryShippedManoeuvreLoadsWithItsTrack) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(testing::manoeuvre_dir())) {
    if (e.path().extension() != ".toml") continue;
    ++n;
    auto s = load_manoeuvre_setup(e.path().string(), testing::manoeuvre_dir());
    ASSERT_TRUE(s.ok()) << s.error().message;
    EXPECT_EQ(s->manoeuvre.name, e.path().stem().string());
  }
  EXPECT_EQ(n, 7);
}

TEST(ManoeuvreFile, AValidMinimalFileLoads) { EXPECT_EQ(error_of(kValid), ""); }

TEST(ManoeuvreFile, OutOfRangeNamesFileLineKeyValueAndRange) {
  const std::string e = error_of(std::string(kValid) + "[start]\nspeed_m_per_s = 250\n");
  EXPECT_EQ(e, "m.toml:7: start.speed_m_per_s = 250 is outside the allowed range [0, 100]");
  EXPECT_EQ(error_of("track = \"flat\"\nmetrics = [\"duration_s\"]\n[stop]\nduration_s = 0\n"),
            "m.toml:4: stop.duration_s = 0 is outside the allowed range [0.001, 3600]");
}

TEST(ManoeuvreFile, EachMistakeIsNamed) {
  struct Case {
    std::string text, expected;
  } cases[] = {
      {std::string(kValid) + "[start]\nsped_m_per_s = 3\n", "m.toml:7: unknown key start.sped_m_per_s (allowed: "},
      {std::string(kValid) + "[driver]\nmode = \"autopilot\"\n",
       "m.toml:7: driver.mode = \"autopilot\" is not allowed: must be one of \"inputs\", \"hold_speed\", \"path_follower\""},
      {"track = \"flat\"\nmetrics = [\"duration_s\", \"lap_time\"]\n[stop]\nduration_s = 1\n",
       "m.toml:2: metrics[1] = \"lap_time\" is not a known metric"},
      {std::string(kValid) + "[[input]]\nat_s = 1.0\n[[input]]\nat_s = 0.5\n",
       "m.toml:9: input[1].at_s = 0.5 is outside the allowed range (1, 3600]"},
      {std::string(kValid) + "[[input]]\nat_s = 0.0\nsteer = 1.5\n", "m.toml:8: input[0].steer = 1.5 is outside the allowed range [-1, 1]"},
      {std::string(kValid) + "[start]\nraise_m = \"high\"\n", "m.toml:7: start.raise_m must be a number in [0, 1]"},
      {"track = \"flat\"\nmetrics = [\"duration_s\"]\n", "m.toml:1: [stop] is missing"},
      {"track = \"../../etc\"\nmetrics = [\"duration_s\"]\n[stop]\nduration_s = 1\n",
       "m.toml:1: track = \"../../etc\" is not allowed: a name of 1..64 characters of [A-Za-z0-9_-] or a path ending in .toml"},
      {std::string(kValid) + "[start]\nspeed_m_per_s = 3\ndesign_speed_multiple = 2\n",
       "m.toml:8: start.speed_m_per_s and start.design_speed_multiple exclude each other"},
      {std::string(kValid) + "[start]\nu_m = 3\n", "m.toml:7: start.u_m / start.v_m need start.at = \"centreline\""},
      {"track = \"flat\"\nmetrics = [\"duration_s\"]\n[stop]\nduration_s = 1\nlap_completed = true\n",
       "m.toml:5: stop.lap_completed = true needs driver.mode = \"path_follower\""},
      {"track = \"flat\"\nmetrics = [\"duration_s\"\n", "m.toml:2:"},
  };
  for (const Case& c : cases) {
    const std::string e = error_of(c.text);
    EXPECT_EQ(e.substr(0, c.expected.size()), c.expected) << "input:\n" << c.text;
  }
}

TEST(ManoeuvreFile, UnknownNameListsTheKnownOnes) {
  auto r = resolve_manoeuvre("sttle", testing::manoeuvre_dir());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("(known: banked_hairpin, braking, bump, lap, launch, settle, step_steer)"),
            std::string::npos)
      << r.error().message;
  EXPECT_FALSE(resolve_manoeuvre("a b", testing::manoeuvre_dir()).ok());
}

TEST(ManoeuvreFile, AStartTheTrackCannotGiveIsARunError) {
  auto s = testing::shipped("launch");
  s.manoeuvre.start.at = StartAt::Centreline;
  s.manoeuvre.start.design_speed_multiple = 2;  // flat ground has no bank
  const auto run = run_manoeuvre(s.manoeuvre, s.track, testing::default_physics());
  ASSERT_FALSE(run);
  EXPECT_NE(run.error().message.find("start.design_speed_multiple needs start.u_m on a banked arc"), std::string::npos);
  EXPECT_EQ(run.error().field, "start.design_speed_multiple");
  EXPECT_EQ(run.error().value, "2");
}

TEST(ManoeuvreFile, ACancelledRunIsTheErrorCancelled) {
  const auto s = testing::shipped("launch");
  const std::atomic<bool> cancel{true};  // polled at tick 0
  const auto run = run_manoeuvre(s.manoeuvre, s.track, testing::default_physics(), &cancel);
  ASSERT_FALSE(run);
  EXPECT_EQ(run.error().message, "cancelled");
}

// Keys: step to throttle 1 at 1 s, ramp linearly to steer 0.5 by 3 s, step brake at 4 s.
TEST(ScheduledInputs, StepsHoldAndRampsInterpolate) {
  std::vector<InputKey> k(3);
  k[0].at_s = 1, k[0].values.throttle = 1;
  k[1].at_s = 3, k[1].values = k[0].values, k[1].values.steer = 0.5, k[1].linear = true;
  k[2].at_s = 4, k[2].values = k[1].values, k[2].values.brake = 1;
  EXPECT_EQ(scheduled_inputs(k, 0.5), InputValues{});
  EXPECT_EQ(scheduled_inputs(k, 1.0).throttle, 1.0);
  EXPECT_DOUBLE_EQ(scheduled_inputs(k, 2.0).steer, 0.25);
  EXPECT_EQ(scheduled_inputs(k, 3.5).steer, 0.5);
  EXPECT_EQ(scheduled_inputs(k, 3.5).brake, 0.0);
  EXPECT_EQ(scheduled_inputs(k, 4.0).brake, 1.0);
  EXPECT_EQ(scheduled_inputs(k, 4.0).throttle, 1.0);
}

TEST(MetricNames, EveryNameCarriesAUnitOrIsACount) {
  for (const MetricInfo& m : kMetricInfos) {
    const std::string n(m.name);
    bool unit = false;
    for (const char* suffix : {"_s", "_m", "_m_per_s2", "_fraction", "_rad", "_rad_per_s", "_n", "_count", "_ticks", "_ratio",
                               "_iterations", "_m_per_s"})
      unit = unit || (n.size() > std::strlen(suffix) && n.compare(n.size() - std::strlen(suffix), std::strlen(suffix), suffix) == 0);
    EXPECT_TRUE(unit) << n;
  }
}

}  // namespace
}  // namespace tunesim
