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
  // The render and encoding threads run under SCHED_IDLE, set before the GL context exists so
  // that llvmpipe's worker threads (created by it) inherit it: a waking sim thread preempts them
  // at once. If that is refused (or off), they run at this nice value instead. [0, 19]
  bool render_threads_sched_idle = true;
  int render_thread_nice = 19;
  // PNG encoding on a second thread, so frame N+1 is drawn while frame N is encoded; the
  // callback then runs on that encoding thread. At most 2 frames wait for encoding.
  bool pipeline_encode = true;
};

}  // namespace tunesim
