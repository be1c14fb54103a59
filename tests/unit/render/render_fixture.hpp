#pragma once
// Shared set-up for the render tests: the gym track, the default tuning, a settled world.
#include <string>
#include <variant>

#include <gtest/gtest.h>

#include "sim_server/config/track_file.hpp"
#include "sim_server/config/tuning_file.hpp"
#include "sim_server/core/world_step.hpp"
#include "sim_server/physics/track.hpp"
#include "sim_server/render/png_codec.hpp"
#include "sim_server/render/renderer.hpp"
#include "sim_server/render/scene_geometry.hpp"
#include "sim_server/tuning/solver.hpp"

namespace tunesim::test {

inline Track load_gym() {
  auto t = load_track_file(std::string(TUNESIM_SOURCE_DIR) + "/data/tracks/gym.toml");
  if (auto* e = t.if_error()) ADD_FAILURE() << e->message;
  return std::move(*t);
}

inline PhysicsParams default_physics() {
  auto d = load_tuning_file(std::string(TUNESIM_SOURCE_DIR) + "/data/tunings/default.toml");
  if (auto* e = d.if_error()) ADD_FAILURE() << e->message;
  SolveResult s = solve(*d);
  EXPECT_TRUE(s.ok);
  return s.physics;
}

// A world driven for ticks with constant throttle so the car moves and trails fill.
inline World driven_world(const Track& track, int ticks, double throttle = 0.4) {
  World w = make_world(track, default_physics());
  TickInputs in;
  in.values.throttle = throttle;
  TickReport report;
  for (int i = 0; i < ticks; ++i) step_world(w, track, in, report);
  return w;
}

inline const uint8_t* pixel(const DecodedImage& img, int x, int y) {
  return &img.rgba[(static_cast<size_t>(y) * img.width + x) * 4];
}

// One renderer (one GL context) with the gym scene for a whole suite, like the render thread has.
class GymRendererSuite : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    track_ = new Track(load_gym());
    renderer_ = new Renderer();
    init_error_ = new std::string(renderer_->init().message());
    if (init_error_->empty()) renderer_->set_scene(build_scene_geometry(*track_));
  }
  static void TearDownTestSuite() {
    delete renderer_;
    delete track_;
    delete init_error_;
    renderer_ = nullptr;
    track_ = nullptr;
    init_error_ = nullptr;
  }
  void SetUp() override { ASSERT_EQ(*init_error_, "") << "OSMesa renderer failed to start"; }

  static inline Track* track_ = nullptr;
  static inline Renderer* renderer_ = nullptr;
  static inline std::string* init_error_ = nullptr;
};

}  // namespace tunesim::test
