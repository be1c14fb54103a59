#include "sim_server/replay/world_processors.hpp"

#include <array>
#include <cassert>

#include "sim_server/replay/layout_processor.hpp"

namespace tunesim {
namespace {

constexpr std::array<const char*, kWheelCount> kWheelNames = {"fl", "fr", "rl", "rr"};

template <class T>
void add(SnapshotRegistry& r, const char* name, const char* what, FieldLayout layout, T& (*access)(World&)) {
  const Result<void> added = r.add(std::make_unique<LayoutProcessor<T>>(name, what, std::move(layout), access));
  assert(added.ok());
  (void)added;
}

// Fields of a plain struct with for_each_field.
template <class T>
FieldLayout plain_layout() {
  return FieldLayout::build<T>([](T& obj, auto&& visit) { for_each_field(obj, visit); });
}

}  // namespace

void register_world_processors(SnapshotRegistry& r) {
  add<uint64_t>(r, "tick", "ticks simulated since start",
                FieldLayout::build<uint64_t>([](uint64_t& t, auto&& visit) { visit("tick", t); }),
                [](World& w) -> uint64_t& { return w.tick; });
  add<ChassisState>(r, "chassis", "chassis rigid body (world frame)", plain_layout<ChassisState>(),
                    [](World& w) -> ChassisState& { return w.car.chassis; });
  using Wheels = std::array<WheelState, kWheelCount>;
  add<Wheels>(r, "wheels", "suspension, spin, steer and contact of the four wheels (fl fr rl rr)",
              FieldLayout::build<Wheels>([](Wheels& ws, auto&& visit) {
                for (int i = 0; i < kWheelCount; ++i)
                  for_each_field(ws[i], [&](const std::string& n, auto& v) { visit(std::string(kWheelNames[i]) + "." + n, v); });
              }),
              [](World& w) -> Wheels& { return w.car.wheels; });
  add<DrivetrainState>(r, "drivetrain", "gear, shift timer, engine rpm", plain_layout<DrivetrainState>(),
                       [](World& w) -> DrivetrainState& { return w.car.drivetrain; });
  add<CarCounters>(r, "counters", "clamp, blocker and Newton counters since reset", plain_layout<CarCounters>(),
                   [](World& w) -> CarCounters& { return w.car.counters; });
  add<InputValues>(r, "input", "input values applied on the last tick", plain_layout<InputValues>(),
                   [](World& w) -> InputValues& { return w.input; });
  add<PhysicsParams>(r, "tuning", "physics parameters in force", plain_layout<PhysicsParams>(),
                     [](World& w) -> PhysicsParams& { return w.params; });
  add<TrailState>(r, "trails", "wheel trail tracer ring buffers", plain_layout<TrailState>(),
                  [](World& w) -> TrailState& { return w.trails; });
  add<EventCoalescerState>(r, "events", "running conditions behind EVENTS' start / end reports",
                           plain_layout<EventCoalescerState>(), [](World& w) -> EventCoalescerState& { return w.events; });
}

}  // namespace tunesim
