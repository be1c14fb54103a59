// LOAD validates the physics a file would run like SET_TUNING validates a tuning: files made
// from a real saved session by editing its keyframe through the replay file API (car mass NaN /
// -1, step time 0 / 1000 s, a step time in the header, a NaN in the car's state) are refused with
// an error naming the field (non-finite values already by the file reader), and the daemon
// keeps ticking. GET_TUNING reports the physics in force after
// REVERT, TAKEOVER and LOAD. LCM ports 7961-7962.
#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>

#include "../server/server_fixture.hpp"
#include "files_support.hpp"
#include "sim_server/replay/replay_file.hpp"
#include "sim_server/replay/snapshot.hpp"
#include "sim_server/replay/world_processors.hpp"

namespace tunesim::testing {
namespace {

using R = tunesim::request_t;
using json = nlohmann::json;

class LoadValidationTest : public ServerTest {
 protected:
  tunesim::reply_t File(int32_t kind, const std::string& name) {
    auto r = c().make_request(kind);
    r.text = name;
    return Request(r);
  }
  double Damper() {
    auto t = Simple(R::GET_TUNING);
    EXPECT_TRUE(t.ok) << t.error;
    return json::parse(t.payload_json)["derived"]["physics"]["suspension.damper_n_s_per_m"].get<double>();
  }
};

// The recording in path with its first keyframe holding edit(world) (the HEAD keyframe, so the
// file stays self-consistent). Read afresh: a Recording is move-only.
Recording edited(const std::string& path, const SnapshotRegistry& reg, void (*edit)(World&)) {
  auto lr = read_recording(path, reg);
  EXPECT_TRUE(lr.ok());
  Recording out = std::move(lr->recording);
  const uint64_t first = out.history.first_tick();
  World w{};
  EXPECT_TRUE(restore_snapshot(reg, *out.keyframes.find(first), w).ok());
  if (edit) edit(w);
  Snapshot s;
  take_snapshot(reg, w, s);
  out.keyframes.put(s, true);
  return out;
}

TEST_P(LoadValidationTest, FilesWithBadPhysicsAreRefusedNamingTheField) {
  TempDir sandbox;
  const std::string data = sandbox / "data";
  Start(261, {"--data-dir", data});
  ASSERT_TRUE(c().wait_for<tunesim::state_t>(c().states_, [](const auto& s) { return s.tick >= 300; }, 8000ms));
  ASSERT_TRUE(File(R::SAVE, "base.tsr").ok);

  SnapshotRegistry reg;
  register_world_processors(reg);
  const std::string base = data + "/base.tsr";
  struct Case {
    const char* name;
    void (*edit)(World&);
    const char* expect;
  };
  const Case cases[] = {
      {"nan_mass.tsr", [](World& w) { w.params.body.car_mass_kg = std::numeric_limits<double>::quiet_NaN(); },
       "HEAD keyframe: component tuning: field body.car_mass_kg at image offset 0 = nan, allowed: a finite number"},
      {"negative_mass.tsr", [](World& w) { w.params.body.car_mass_kg = -1; },
       "tuning.body.car_mass_kg = -1 is not allowed: must be in (0, 100000] kg"},
      {"zero_dt.tsr", [](World& w) { w.params.tick_dt_s = 0; },
       "tuning.tick_dt_s = 0 is not allowed: must be 0.001 s, this daemon's step time (--dt)"},
      {"slow_dt.tsr", [](World& w) { w.params.tick_dt_s = 1000; },
       "tuning.tick_dt_s = 1000 is not allowed: must be 0.001 s, this daemon's step time (--dt)"},
      {"inf_tyre.tsr", [](World& w) { w.params.tyre.radius_m = std::numeric_limits<double>::infinity(); },
       "HEAD keyframe: component tuning: field tyre.radius_m at image offset"},
      {"nan_position.tsr",
       [](World& w) { w.car.chassis.position_m.z() = std::numeric_limits<double>::quiet_NaN(); },
       "HEAD keyframe: component chassis: field position_m.z at image offset 16 = nan, allowed: a finite number"},
  };
  for (const auto& k : cases) ASSERT_TRUE(write_recording(data + "/" + k.name, edited(base, reg, k.edit)).ok());
  Recording slow_header = edited(base, reg, nullptr);
  slow_header.header.tick_dt_s = 1000;
  ASSERT_TRUE(write_recording(data + "/slow_header.tsr", slow_header).ok());
  Recording other_dt = edited(base, reg, nullptr);
  other_dt.header.tick_dt_s = 0.002;
  ASSERT_TRUE(write_recording(data + "/other_dt.tsr", other_dt).ok());

  StateWatch watch(c());
  for (const auto& k : cases) {
    auto rep = File(R::LOAD, k.name);
    EXPECT_FALSE(rep.ok) << k.name;
    EXPECT_NE(rep.error.find(k.expect), std::string::npos) << rep.error;
    EXPECT_NE(rep.error.find(std::string("LOAD: ") + k.name + ": "), std::string::npos) << rep.error;
  }
  auto slow = File(R::LOAD, "slow_header.tsr");
  EXPECT_FALSE(slow.ok);
  EXPECT_NE(slow.error.find("head.tick_dt_s"), std::string::npos) << slow.error;
  auto other = File(R::LOAD, "other_dt.tsr");
  EXPECT_FALSE(other.ok);
  EXPECT_NE(other.error.find("header.tick_dt_s = 0.002 s is not allowed: must be 0.001 s"), std::string::npos) << other.error;
  auto good = File(R::LOAD, "base.tsr");
  EXPECT_TRUE(good.ok) << good.error;
  watch.stop();
  EXPECT_LT(watch.longest_gap_ms(), 500);
  auto hist = Simple(R::HISTORY);
  EXPECT_EQ(json::parse(hist.payload_json)["mode"], "replaying") << "only the good file was adopted";
}

TEST_P(LoadValidationTest, GetTuningReportsThePhysicsInForceAfterRevertTakeoverAndLoad) {
  TempDir sandbox;
  const std::string data = sandbox / "data";
  Start(262, {"--paused", "--data-dir", data});
  ASSERT_TRUE(Step(200).ok);
  const double original = Damper();
  auto set = c().make_request(R::SET_TUNING_VALUES);
  set.text = "suspension.damping_factor=0.9";
  auto s = Request(set);
  ASSERT_TRUE(s.ok) << s.error;
  ASSERT_TRUE(Step(200).ok);  // tick 400; the retune applied at tick 201
  const double retuned = Damper();
  ASSERT_NE(retuned, original);
  ASSERT_TRUE(File(R::SAVE, "two_tunings.tsr").ok);

  auto revert = c().make_request(R::REVERT);
  revert.tick = 100;
  ASSERT_TRUE(Request(revert).ok);
  EXPECT_EQ(Damper(), original) << "REVERT to a tick before the retune";
  auto t = json::parse(Simple(R::GET_TUNING).payload_json);
  EXPECT_FALSE(t["designer_in_force"].get<bool>());
  EXPECT_NE(t["source"].get<std::string>().find("REVERT"), std::string::npos) << t["source"];
  // Replaying past tick 201 applies the recorded retune.
  ASSERT_TRUE(Step(150).ok);
  EXPECT_EQ(Damper(), retuned) << "the replayed retune at tick 201";
  ASSERT_TRUE(Simple(R::TAKEOVER).ok);
  EXPECT_EQ(Damper(), retuned);

  auto revert2 = c().make_request(R::REVERT);
  revert2.tick = 50;
  ASSERT_TRUE(Request(revert2).ok);
  ASSERT_TRUE(Simple(R::TAKEOVER).ok);
  EXPECT_EQ(Damper(), original) << "TAKEOVER at tick 50 runs the original tuning";

  set.request_id = c().make_request(R::SET_TUNING_VALUES).request_id;
  auto again = Request(set);
  ASSERT_TRUE(again.ok) << again.error;
  ASSERT_TRUE(Step(5).ok);
  EXPECT_EQ(Damper(), retuned);
  auto loaded = File(R::LOAD, "two_tunings.tsr");
  ASSERT_TRUE(loaded.ok) << loaded.error;
  EXPECT_EQ(Damper(), original) << "the file starts at tick 0 with the original tuning";
  EXPECT_NE(json::parse(Simple(R::GET_TUNING).payload_json)["source"].get<std::string>().find("two_tunings.tsr"),
            std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(Lcm, LoadValidationTest, ::testing::Values("lcm"), TransportName);

}  // namespace
}  // namespace tunesim::testing
