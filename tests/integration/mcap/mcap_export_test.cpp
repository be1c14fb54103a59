// tunesim-replay export, end to end: a scripted recording (path follower, gearbox events, a
// retune) saved to a real file, exported by the real binary, and read back twice: with the
// vendored C++ reader (values against the replay's own state at those ticks, via seek) and with
// the Python `mcap` package + jsonschema (read_mcap.py), an implementation independent of the
// writer.
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <variant>
#include <vector>

#include <mcap/reader.hpp>

#include "tests/integration/mcap/mcap_test_support.hpp"
#include "tests/unit/replay/replay_test_support.hpp"
#include "sim_server/replay/replay_engine.hpp"
#include "sim_server/replay/replay_file.hpp"

namespace tunesim::test {
namespace {

using json = nlohmann::json;

constexpr uint64_t kTicks = 6000;
constexpr uint64_t kRetuneTick = 5401;

// 6 s of the scripted session (gearbox events at ticks 5000 and 5300) with a retune applied on
// tick 5401, saved once per test process.
const std::string& recording_file() {
  static const std::string path = [] {
    const std::string p = temp_path("mcap_source.tsr");
    Session s;
    EXPECT_TRUE(s.replay.set_recording(true).ok());
    s.drive(kRetuneTick - 1);
    PhysicsParams tuned = s.loop.world().params;
    tuned.tyre.friction_coefficient = 0.95;
    s.loop.live_inputs().tuning = tuned;
    s.drive(kTicks - (kRetuneTick - 1));
    EXPECT_EQ(s.loop.world().tick, kTicks);
    EXPECT_TRUE(s.replay.save(p).ok());
    std::atexit([] { ::unlink(temp_path("mcap_source.tsr").c_str()); });
    return p;
  }();
  return path;
}

const Recording& recording() {
  static const LoadedRecording loaded = [] {
    auto r = read_recording(recording_file(), Env::get().registry);
    if (!r.ok()) throw std::runtime_error("recording does not load");
    return std::move(*r);
  }();
  return loaded.recording;
}

struct Read {
  std::map<std::string, std::vector<std::pair<uint64_t, json>>> by_topic;  // (log time, message)
  std::map<std::string, std::string> schema_of;                              // topic -> schema name
  std::map<std::string, std::string> encoding_of;                            // topic -> message encoding
};

// Every message of the file, read with the vendored C++ reader.
Read read_cpp(const std::string& path) {
  Read r;
  mcap::McapReader reader;
  const auto status = reader.open(path);
  EXPECT_TRUE(status.ok()) << status.message;
  if (!status.ok()) return r;
  for (const auto& view : reader.readMessages()) {
    const std::string topic = view.channel->topic;
    r.schema_of[topic] = view.schema->name;
    r.encoding_of[topic] = view.channel->messageEncoding;
    const std::string text(reinterpret_cast<const char*>(view.message.data), view.message.dataSize);
    r.by_topic[topic].emplace_back(view.message.logTime, json::parse(text));
  }
  reader.close();
  return r;
}

TEST(McapExport, StateAtTheChosenRateEqualsTheReplayStateAtThoseTicks) {
  const std::string out = temp_path("export_50hz.mcap");
  ::unlink(out.c_str());
  const auto [code, text] = run_command(split_words(std::string(TUNESIM_BIN_DIR) + "/tunesim-replay export " + recording_file() +
                                        " -o " + out + " --state-rate 50 --json"));
  ASSERT_EQ(code, 0) << text;
  const json summary = json::parse(text);
  // 50 Hz at dt = 1 ms: every 1 / (0.001 * 50) = 20 ticks; ticks 0, 20, ..., 6000 = 6000 / 20 + 1.
  EXPECT_EQ(summary["state_every_ticks"], 20);
  const size_t expected_states = kTicks / 20 + 1;

  const Read r = read_cpp(out);
  ASSERT_EQ(r.by_topic.count("TUNESIM/sim/STATE"), 1u);
  const auto& states = r.by_topic.at("TUNESIM/sim/STATE");
  ASSERT_EQ(states.size(), expected_states);
  EXPECT_EQ(r.schema_of.at("TUNESIM/sim/STATE"), "tunesim.state_t");
  EXPECT_EQ(r.encoding_of.at("TUNESIM/sim/STATE"), "json");

  const Env& env = Env::get();
  for (size_t i = 0; i < states.size(); ++i) {
    const auto& [log_time, s] = states[i];
    const uint64_t tick = 20 * i;
    ASSERT_EQ(s["tick"].get<uint64_t>(), tick);
    EXPECT_EQ(log_time, tick * 1000000u) << "log time is tick * dt in ns";
    EXPECT_FALSE(s.contains("auth_tag"));
    if (i % 10 != 0 && i + 1 != states.size()) continue;  // the replay's state at every 10th message
    World w{};
    ASSERT_TRUE(seek(env.registry, env.track, recording(), tick, w).ok());
    const ChassisState& c = w.car.chassis;
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(s["position_m"][k].get<double>(), c.position_m[k]) << "tick " << tick;
      EXPECT_EQ(s["velocity_m_per_s"][k].get<double>(), c.velocity_m_per_s[k]) << "tick " << tick;
    }
    EXPECT_EQ(s["orientation_wxyz"][0].get<double>(), c.orientation.w());
    EXPECT_EQ(s["orientation_wxyz"][3].get<double>(), c.orientation.z());
    // |v| by hand from the replayed velocity.
    const double v = std::sqrt(c.velocity_m_per_s[0] * c.velocity_m_per_s[0] +
                               c.velocity_m_per_s[1] * c.velocity_m_per_s[1] +
                               c.velocity_m_per_s[2] * c.velocity_m_per_s[2]);
    EXPECT_NEAR(s["speed_m_per_s"].get<double>(), v, 1e-12 * (1 + v));
    for (int k = 0; k < 4; ++k) {
      EXPECT_EQ(s["wheels"][k]["suspension_length_m"].get<double>(), w.car.wheels[k].suspension_length_m);
      EXPECT_EQ(s["wheels"][k]["normal_force_n"].get<double>(), w.car.wheels[k].normal_force_n);
      EXPECT_EQ(s["wheels"][k]["spin_rad_per_s"].get<double>(), w.car.wheels[k].spin_rad_per_s);
    }
    EXPECT_EQ(s["engine_rpm"].get<double>(), w.car.drivetrain.engine_rpm);
    EXPECT_EQ(s["gear"].get<int>(), w.car.drivetrain.gear);
    EXPECT_EQ(s["throttle"].get<double>(), w.input.throttle);
    EXPECT_EQ(s["steer"].get<double>(), w.input.steer);
    EXPECT_DOUBLE_EQ(s["sim_time_s"].get<double>(), double(tick) * 0.001);
    EXPECT_EQ(s["tuning_revision"].get<int>(), tick >= kRetuneTick ? 1 : 0);
  }
  // The car moved: the comparison above is not of a car at rest.
  EXPECT_GT(states.back().second["speed_m_per_s"].get<double>(), 1.0);
  if (!HasFailure()) ::unlink(out.c_str());
}

TEST(McapExport, InputsEventsAndTuningAreThoseOfTheRecording) {
  const std::string out = temp_path("export_channels.mcap");
  ::unlink(out.c_str());
  const auto [code, text] = run_command(split_words(std::string(TUNESIM_BIN_DIR) + "/tunesim-replay export " + recording_file() +
                                        " -o " + out + " --state-rate 10"), true);
  ASSERT_EQ(code, 0) << text;
  const Read r = read_cpp(out);
  const History& h = recording().history;

  // INPUT: one message on every tick whose input values changed (found here through the
  // history's values_at, not the cursor the exporter reads) or that carried events.
  std::set<uint64_t> changed_ticks;
  for (uint64_t t = h.first_tick() + 1; t <= h.last_tick(); ++t)
    if (!(h.values_at(t) == h.values_at(t - 1))) changed_ticks.insert(t);
  changed_ticks.insert({5000, 5300});  // ToggleAutoGearbox, ShiftDown (replay_test_support.hpp)
  std::set<uint64_t> input_ticks;
  for (const auto& [log_time, m] : r.by_topic.at("TUNESIM/sim/INPUT")) {
    const uint64_t t = m["seq"].get<uint64_t>();
    input_ticks.insert(t);
    EXPECT_EQ(log_time, t * 1000000u);
    const InputValues v = h.values_at(t);
    EXPECT_EQ(m["throttle"].get<double>(), v.throttle) << "tick " << t;
    EXPECT_EQ(m["steer"].get<double>(), v.steer) << "tick " << t;
    // value_mask: bit 1 throttle, 2 brake, 4 steer (msgs/input_t.lcm), set where it changed.
    const InputValues prev = h.values_at(t - 1);
    EXPECT_EQ(m["value_mask"].get<int>(), (v.throttle != prev.throttle ? 1 : 0) | (v.brake != prev.brake ? 2 : 0) |
                                              (v.steer != prev.steer ? 4 : 0) | (v.handbrake != prev.handbrake ? 8 : 0))
        << "tick " << t;
    if (t == 5000) {
      EXPECT_EQ(m["events"], json::array({4}));
    }
    if (t == 5300) {
      EXPECT_EQ(m["events"], json::array({3}));
    }
  }
  EXPECT_EQ(input_ticks, changed_ticks);
  // Full throttle from tick 1, the two gearbox events, then the path follower easing off
  // before the first bend.
  EXPECT_GE(input_ticks.size(), 5u);
  EXPECT_TRUE(input_ticks.count(1));

  // TUNING: the start tuning (revision 0, tick 0) and the retune (revision 1 at its tick).
  const auto& tunings = r.by_topic.at("TUNESIM/sim/TUNING");
  ASSERT_EQ(tunings.size(), 2u);
  EXPECT_EQ(tunings[0].second["revision"], 0);
  EXPECT_EQ(tunings[0].second["applied_tick"], 0);
  EXPECT_EQ(tunings[1].second["revision"], 1);
  EXPECT_EQ(tunings[1].second["applied_tick"], kRetuneTick);
  EXPECT_EQ(tunings[1].first, kRetuneTick * 1000000u);
  EXPECT_TRUE(json::accept(tunings[1].second["derived_json"].get<std::string>()));
  EXPECT_NE(tunings[0].second["derived_json"], tunings[1].second["derived_json"]) << "friction changed";

  // EVENTS: stamped with their own tick; the auto gearbox shifted while the car accelerated.
  const auto& events = r.by_topic.at("TUNESIM/sim/EVENTS");
  ASSERT_FALSE(events.empty());
  bool shifted = false;
  for (const auto& [log_time, e] : events) {
    EXPECT_EQ(log_time, e["tick"].get<uint64_t>() * 1000000u);
    EXPECT_EQ(e["count"].get<size_t>(), e["events"].size());
    for (const auto& ev : e["events"]) shifted = shifted || ev["name"] == "GEAR_SHIFT";
  }
  EXPECT_TRUE(shifted);
  if (!HasFailure()) ::unlink(out.c_str());
}

TEST(McapExport, PythonMcapReaderSeesSchemasCountsAndValidJson) {
  const std::string out = temp_path("export_py.mcap");
  ::unlink(out.c_str());
  const auto [code, text] = run_command(split_words(std::string(TUNESIM_BIN_DIR) + "/tunesim-replay export " + recording_file() +
                                        " -o " + out + " --state-rate 100 --json"));
  ASSERT_EQ(code, 0) << text;
  const json summary = json::parse(text);
  const json py = read_with_python(out);
  ASSERT_TRUE(py.is_object()) << py;
  EXPECT_EQ(py["schemas"]["tunesim.state_t"], "jsonschema");
  EXPECT_EQ(py["schemas"]["tunesim.input_t"], "jsonschema");
  EXPECT_EQ(py["schemas"]["tunesim.events_t"], "jsonschema");
  EXPECT_EQ(py["schemas"]["tunesim.tuning_t"], "jsonschema");
  uint64_t total = 0;
  for (const char* name : {"STATE", "INPUT", "EVENTS", "TUNING"}) {
    const json& c = py["channels"][std::string("TUNESIM/sim/") + name];
    ASSERT_TRUE(c.is_object()) << name;
    EXPECT_EQ(c["message_encoding"], "json") << name;
    EXPECT_EQ(c["count"], summary["messages"][name]) << name;
    EXPECT_EQ(c["invalid"], 0) << name << ": " << c["first_error"];
    EXPECT_TRUE(c["log_times_ascending"].get<bool>()) << name;
    EXPECT_TRUE(c["publish_equals_log"].get<bool>()) << name;
    total += c["count"].get<uint64_t>();
  }
  // 100 Hz: every 10 ticks, ticks 0 .. 6000.
  EXPECT_EQ(py["channels"]["TUNESIM/sim/STATE"]["count"], kTicks / 10 + 1);
  EXPECT_EQ(py["channels"]["TUNESIM/sim/STATE"]["last_log_time"], kTicks * 1000000u);
  EXPECT_EQ(py["summary_message_count"], total) << "the summary's statistics agree with the messages";
  EXPECT_EQ(py["metadata"]["tunesim"]["track"], "gym");
  if (!HasFailure()) ::unlink(out.c_str());
}

TEST(McapExport, FramesAreFoxgloveCompressedImagesAtTheFrameRate) {
  const std::string out = temp_path("export_frames.mcap");
  ::unlink(out.c_str());
  const auto [code, text] = run_command(split_words(std::string(TUNESIM_BIN_DIR) + "/tunesim-replay export " + recording_file() +
                                        " -o " + out + " --state-rate 10 --frames --size 160x90 --frame-rate 2 --json"));
  ASSERT_EQ(code, 0) << text;
  const json py = read_with_python(out);
  const json& c = py["channels"]["TUNESIM/sim/FRAME"];
  ASSERT_TRUE(c.is_object()) << py;
  EXPECT_EQ(c["schema"], "foxglove.CompressedImage");
  EXPECT_EQ(c["invalid"], 0) << c["first_error"];
  // What Foxglove's image panel reads: the same fields and types as Foxglove's own schema
  // (@foxglove/schemas), and every message valid under it.
  EXPECT_EQ(c["official_schema_matches"], true);
  EXPECT_EQ(c["official_invalid"], 0);
  // 2 Hz at dt = 1 ms: every 500 ticks, ticks 0, 500, ..., 6000 = 13 frames.
  ASSERT_EQ(c["count"], kTicks / 500 + 1);
  for (size_t i = 0; i < c["images"].size(); ++i) {
    const json& im = c["images"][i];
    EXPECT_EQ(im["format"], "png");
    EXPECT_EQ(im["size"], json::array({160, 90})) << "IHDR of the decoded PNG";
    EXPECT_EQ(im["stamp_ns"], i * 500 * 1000000u);
  }
  if (!HasFailure()) ::unlink(out.c_str());
}

TEST(McapExport, BadInputNamesTheValueAndTheRange) {
  const std::string bin = std::string(TUNESIM_BIN_DIR) + "/tunesim-replay export ";
  const std::string out = temp_path("export_bad.mcap");
  ::unlink(out.c_str());
  struct Case {
    std::string args, expected;
  };
  const std::vector<Case> cases = {
      {"/nonexistent/none.tsr -o " + out, "/nonexistent/none.tsr"},
      {recording_file() + " -o /nonexistent/dir/out.mcap", "output = '/nonexistent/dir/out.mcap': cannot create"},
      {recording_file() + " -o " + out + " --state-rate 0", "state-rate = 0 is not allowed: must be in (0, 1000] Hz"},
      {recording_file() + " -o " + out + " --state-rate nan", "state-rate = nan is not allowed: must be in (0, 1000] Hz"},
      {recording_file() + " -o " + out + " --state-rate 1000.5", "state-rate = 1000.5 is not allowed: must be in (0, 1000] Hz"},
      {recording_file() + " -o " + out + " --frames --frame-rate -1", "frame-rate = -1 is not allowed: must be in (0, 1000] Hz"},
      {recording_file() + " -o " + out + " --frames --size 10x10", "size = '10x10'"},
      {recording_file() + " -o " + out + " --frames --camera fisheye", "camera = 'fisheye' is not one of chase, orbit, top"},
  };
  for (const Case& c : cases) {
    const auto [code, text] = run_command(split_words(bin + c.args), true);
    EXPECT_EQ(code, 2) << c.args << ": " << text;
    EXPECT_NE(text.find(c.expected), std::string::npos) << c.args << ": " << text;
    EXPECT_NE(::access(out.c_str(), F_OK), 0) << "nothing written for " << c.args;
  }
  // An existing output is never replaced without --overwrite.
  write_bytes(out, {'k', 'e', 'e', 'p'});
  const auto [code, text] = run_command(split_words(bin + recording_file() + " -o " + out), true);
  EXPECT_EQ(code, 2) << text;
  EXPECT_NE(text.find("already exists (pass --overwrite"), std::string::npos) << text;
  EXPECT_EQ(read_text(out), "keep");
  const auto [code2, text2] = run_command(split_words(bin + recording_file() + " -o " + out + " --overwrite"), true);
  EXPECT_EQ(code2, 0) << text2;
  EXPECT_EQ(read_text(out).substr(0, 8), "\x89MCAP0\r\n");
  ::unlink(out.c_str());
}

}  // namespace
}  // namespace tunesim::test
