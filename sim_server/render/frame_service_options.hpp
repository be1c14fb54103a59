#pragma once
// Settings of a FrameService: renderer options, track mesh sampling and the queue bound.
#include <cstddef>

#include "sim_server/render/renderer.hpp"
#include "sim_server/render/scene_geometry.hpp"

namespace tunesim {

struct FrameServiceOptions {
  RendererOptions renderer;
  SceneGeometryOptions geometry;
  size_t max_queue_depth = 4;  // requests waiting beyond this are refused with an error reply
};

}  // namespace tunesim
