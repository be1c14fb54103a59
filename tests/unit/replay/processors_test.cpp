// Snapshot processors: every registered processor round-trips bit-exactly, stepping after a
// load matches stepping without it, bad images are rejected with the field named.
#include <cstring>

#include "replay_test_support.hpp"
#include "sim_server/replay/desync.hpp"
#include "sim_server/replay/layout_processor.hpp"

namespace tunesim::test {
namespace {

// A world that has driven a while: every component holds non-default values.
World driven_world(uint64_t ticks) {
  Env& env = Env::get();
  World w = make_world(env.track, env.params);
  PathFollower driver(env.track);
  TickInputs in;
  TickReport report;
  for (uint64_t i = 0; i < ticks; ++i) {
    if (i % 10 == 0) in.values = driver.drive(observe(w.car));
    in.events.clear();
    if (i == 700) in.events.push_back(InputEvent::ShiftDown);
    step_world(w, env.track, in, report);
  }
  return w;
}

TEST(Processors, RegistryHasEveryWorldComponent) {
  const auto& r = Env::get().registry;
  for (const char* name : {"tick", "chassis", "wheels", "drivetrain", "counters", "input", "tuning", "trails", "events"})
    EXPECT_GE(r.find(name), 0) << name;
  SnapshotRegistry again;
  register_world_processors(again);
  const Result<void> null = again.add(nullptr);
  ASSERT_FALSE(null.ok());
  EXPECT_EQ(null.error().message, "snapshot registry: null processor");
  auto dup = std::make_unique<LayoutProcessor<uint64_t>>(
      "tick", "a second tick", FieldLayout::build<uint64_t>([](uint64_t& t, auto&& visit) { visit("tick", t); }),
      [](World& w) -> uint64_t& { return w.tick; });
  const Result<void> twice = again.add(std::move(dup));
  ASSERT_FALSE(twice.ok());
  EXPECT_EQ(twice.error().message, "snapshot registry: component 'tick' is already registered");
  EXPECT_EQ(twice.error().field, "name");
  EXPECT_EQ(twice.error().value, "tick");
  EXPECT_EQ(again.size(), r.size());
  for (size_t i = 0; i < r.size(); ++i) EXPECT_NE(r.at(i).describe().find(r.at(i).name()), std::string::npos);
}

TEST(Processors, SaveLoadSaveIsIdenticalForEveryProcessor) {
  const auto& reg = Env::get().registry;
  const World a = driven_world(3000);
  for (size_t i = 0; i < reg.size(); ++i) {
    const auto& p = reg.at(i);
    std::vector<uint8_t> first, second;
    p.save(a, first);
    ASSERT_EQ(first.size(), p.byte_size()) << p.name();
    World b = make_world(Env::get().track, Env::get().params);  // a different state
    const Result<void> loaded = p.load(first, b);
    ASSERT_TRUE(loaded.ok()) << p.name() << ": " << loaded.message();
    p.save(b, second);
    EXPECT_EQ(first, second) << p.name();
    EXPECT_TRUE(p.diff(first, second).empty()) << p.name();
  }
}

TEST(Processors, WholeSnapshotRoundTripAndSteppingAfterLoadMatches) {
  Env& env = Env::get();
  const auto& reg = env.registry;
  World original = driven_world(4000);
  Snapshot s1, s2;
  take_snapshot(reg, original, s1);
  World loaded = make_world(env.track, env.params);
  const Result<void> restored = restore_snapshot(reg, s1, loaded);
  ASSERT_TRUE(restored.ok()) << restored.message();
  take_snapshot(reg, loaded, s2);
  EXPECT_EQ(s1.bytes, s2.bytes);
  EXPECT_EQ(s1.crc, s2.crc);
  // Step both 2000 ticks with the same inputs: identical bytes every 100 ticks.
  PathFollower d1(env.track), d2(env.track);
  TickInputs in1, in2;
  TickReport r1, r2;
  for (int i = 0; i < 2000; ++i) {
    if (i % 10 == 0) {
      in1.values = d1.drive(observe(original.car));
      in2.values = d2.drive(observe(loaded.car));
    }
    step_world(original, env.track, in1, r1);
    step_world(loaded, env.track, in2, r2);
    if (i % 100 == 99) {
      take_snapshot(reg, original, s1);
      take_snapshot(reg, loaded, s2);
      ASSERT_EQ(s1.bytes, s2.bytes) << "tick " << original.tick;
    }
  }
  EXPECT_EQ(original.tick, 6000u);
}

TEST(Processors, DiffNamesFieldsWithBothValues) {
  const auto& reg = Env::get().registry;
  World a = driven_world(1500);
  World b = a;
  const int chassis = reg.find("chassis");
  ASSERT_TRUE(reg.at(chassis).perturb(b, "velocity_m_per_s.y"));
  EXPECT_FALSE(reg.at(chassis).perturb(b, "no_such_field"));
  Snapshot sa, sb;
  take_snapshot(reg, a, sa);
  take_snapshot(reg, b, sb);
  const auto d = diff_snapshots(reg, sa, sb);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].component, "chassis");
  EXPECT_EQ(d[0].field, "velocity_m_per_s.y");
  EXPECT_NE(d[0].recorded, d[0].replayed);
  EXPECT_EQ(differing_components(reg, sa.crc, sb.crc), std::vector<std::string>{"chassis"});
  EXPECT_NE(sa.crc.whole, sb.crc.whole);
}

TEST(Processors, BadImagesAreRejectedNamingTheField) {
  const auto& reg = Env::get().registry;
  World w = driven_world(10);
  const auto& wheels = reg.at(reg.find("wheels"));
  std::vector<uint8_t> img;
  wheels.save(w, img);
  std::vector<uint8_t> short_img(img.begin(), img.end() - 1);
  const World before = w;
  const Result<void> short_load = wheels.load(short_img, w);
  ASSERT_FALSE(short_load.ok());
  EXPECT_NE(short_load.error().message.find("expected " + std::to_string(img.size())), std::string::npos);
  EXPECT_EQ(short_load.error().field, "wheels.image_bytes");
  EXPECT_EQ(short_load.error().value, std::to_string(img.size() - 1));
  EXPECT_EQ(short_load.error().range, std::to_string(img.size()));
  // The last byte of the wheels image is rr.sliding, a bool.
  img.back() = 7;
  const Result<void> bad_bool = wheels.load(img, w);
  ASSERT_FALSE(bad_bool.ok());
  const std::string err = bad_bool.error().message;
  EXPECT_NE(err.find("rr.sliding"), std::string::npos) << err;
  EXPECT_NE(err.find("allowed 0 or 1"), std::string::npos) << err;
  EXPECT_EQ(bad_bool.error().field, "wheels.rr.sliding");
  EXPECT_EQ(bad_bool.error().value, "7");
  EXPECT_EQ(bad_bool.error().range, "0 or 1");
  Snapshot a, b;
  take_snapshot(reg, before, a);
  take_snapshot(reg, w, b);
  EXPECT_EQ(a.bytes, b.bytes);  // unchanged on error
}

TEST(FaultInjection, ParsesAndRejectsWithClearErrors) {
  const auto& reg = Env::get().registry;
  auto ok = parse_fault_injection("1234:chassis.position_m.x", reg);
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ(ok->tick, 1234u);
  EXPECT_EQ(ok->field, "position_m.x");
  auto msg = [&](const char* s) {
    auto r = parse_fault_injection(s, reg);
    return r.ok() ? std::string() : r.error().message;
  };
  EXPECT_NE(msg("12:nope.x").find("'nope' is not a component"), std::string::npos);
  EXPECT_NE(msg("12:chassis.nope").find("'nope' is not a field of chassis"), std::string::npos);
  EXPECT_NE(msg("x:chassis.position_m.x").find("inject_desync.tick"), std::string::npos);
  EXPECT_NE(msg("0:chassis.position_m.x").find("must be >= 1"), std::string::npos);
  EXPECT_NE(msg("chassis").find("TICK:COMPONENT.FIELD"), std::string::npos);
  // The parts of the error, for clients that show them apart.
  const auto bad_field = parse_fault_injection("12:chassis.nope", reg);
  ASSERT_FALSE(bad_field.ok());
  EXPECT_EQ(bad_field.error().field, "inject_desync.field");
  EXPECT_EQ(bad_field.error().value, "nope");
}

}  // namespace
}  // namespace tunesim::test
