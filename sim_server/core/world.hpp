#pragma once
// The world: all simulation state, owned by the sim thread. Plain data: every component is
// visited by for_each_field, and a SnapshotProcessor per component saves / loads / diffs it.
#include <array>
#include <cstdint>
#include <vector>

#include "sim_server/core/event_coalescer.hpp"
#include "sim_server/physics/input.hpp"
#include "sim_server/physics/car_state.hpp"

namespace tunesim {

// Wheel trail tracers: the contact (or wheel bottom when airborne) sampled every
// kTrailSampleTicks ticks into a ring buffer per wheel. Render-only, but part of the state.
constexpr int kTrailCapacity = 64;
constexpr int kTrailSampleTicks = 25;
struct TrailPoint {
  Vec3 position_m{0, 0, 0};
  bool airborne = false;
};
struct TrailState {
  std::array<std::array<TrailPoint, kTrailCapacity>, kWheelCount> points{};
  uint32_t next = 0;   // ring index of the next write (shared by all wheels)
  uint32_t count = 0;  // valid points per wheel, <= kTrailCapacity
};

struct World {
  uint64_t tick = 0;     // ticks simulated since start; sim time = tick * params.tick_dt_s
  CarState car;
  InputValues input;     // values applied on the last tick
  PhysicsParams params;  // tuning in force
  TrailState trails;
  EventCoalescerState events;  // running conditions behind EVENTS' start / end reports
};

template <class V>
void for_each_field(TrailState& t, V&& visit) {
  for (int w = 0; w < kWheelCount; ++w)
    for (int i = 0; i < kTrailCapacity; ++i) {
      const std::string base = "points[" + std::to_string(w) + "][" + std::to_string(i) + "]";
      visit_vec3(base + ".position_m", t.points[w][i].position_m, visit);
      visit(base + ".airborne", t.points[w][i].airborne);
    }
  visit("next", t.next);
  visit("count", t.count);
}

}  // namespace tunesim
