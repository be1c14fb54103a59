#pragma once
// Shared set-up for the physics tests: solved tunings, tracks from data/, state hashing.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <variant>

#include "sim_server/config/track_file.hpp"
#include "sim_server/core/world_step.hpp"
#include "sim_server/tuning/solver.hpp"

namespace tunesim::testing {

inline PhysicsParams solved(const DesignerParams& d) {
  SolveResult r = solve(d, 0.001, false);
  EXPECT_TRUE(r.ok) << (r.errors.empty() ? "" : r.errors[0].message);
  return r.physics;
}

inline PhysicsParams default_physics() { return solved(default_designer_params()); }

inline Track load_track(const std::string& name) {
  auto t = load_track_file(std::string(TUNESIM_SOURCE_DIR) + "/data/tracks/" + name);
  if (auto* e = t.if_error()) {
    ADD_FAILURE() << e->message;
    return Track::flat_ground();
  }
  return std::move(*t);
}

// FNV-1a over every field of every world component, in for_each_field order.
struct StateHasher {
  uint64_t h = 1469598103934665603ULL;
  template <class T>
  void operator()(const std::string&, T& v) {
    unsigned char bytes[sizeof(T)];
    std::memcpy(bytes, &v, sizeof(T));
    for (unsigned char b : bytes) h = (h ^ b) * 1099511628211ULL;
  }
};

inline uint64_t hash_world(World w) {
  StateHasher hs;
  hs("tick", w.tick);
  for_each_field(w.car.chassis, hs);
  for (auto& wheel : w.car.wheels) for_each_field(wheel, hs);
  for_each_field(w.car.drivetrain, hs);
  for_each_field(w.car.counters, hs);
  for_each_field(w.input, hs);
  for_each_field(w.params, hs);
  for_each_field(w.trails, hs);
  return hs.h;
}

// Deterministic input pattern: xorshift64, held for a random 50..500 ticks each.
struct RandomDriver {
  uint64_t state;
  int hold = 0;
  InputValues current;
  explicit RandomDriver(uint64_t seed) : state(seed) {}
  double next01() {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return static_cast<double>(state >> 11) / 9007199254740992.0;
  }
  InputValues next() {
    if (hold-- <= 0) {
      hold = 50 + static_cast<int>(next01() * 450);
      current.throttle = next01();
      current.brake = next01() < 0.2 ? next01() : 0;
      current.steer = 2 * next01() - 1;
      current.handbrake = next01() < 0.05 ? 1 : 0;
    }
    return current;
  }
};

}  // namespace tunesim::testing
