#pragma once
// Offscreen frames of the simulation: an OSMesa context on its own render thread, fed with
// copies of the world, so rendering never delays a tick. Thread-safe request(); one callback
// per request, on the render thread.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sim_server/core/math.hpp"
#include "sim_server/core/world.hpp"
#include "sim_server/physics/track.hpp"
#include "sim_server/util/result.hpp"

namespace tunesim {

enum class CameraKind : uint8_t { Chase = 0, Orbit = 1, TopDown = 2, Free = 3 };
enum class FrameFormat : uint8_t { Png = 0, RawRgba = 1 };
constexpr int kMaxFrameWidth = 1920;
constexpr int kMaxFrameHeight = 1080;

struct FrameParams {
  int width = 640;    // [16, 1920]
  int height = 360;   // [16, 1080]
  CameraKind camera = CameraKind::Chase;
  FrameFormat format = FrameFormat::Png;
  double orbit_angle_rad = 0;            // Orbit: angle around the car
  Vec3 eye_m{0, 0, 10}, target_m{0, 0, 0};  // Free camera
  bool hud = true;
  bool legend = false;        // legend of the debug shapes' colours
  double camera_distance_m = 0;  // Chase / Orbit distance, TopDown height; 0 = default, else [1, 500]
  double camera_height_m = 0;    // Chase / Orbit eye height above the car; 0 = default, else [0.1, 200]
};

// What a frame shows besides the world (HUD text).
struct FrameOverlay {
  bool paused = false;
  bool replaying = false;
};

struct FrameResult {
  bool ok = false;
  std::string error;          // names the field / cause when !ok
  uint64_t tick = 0;          // the tick the frame shows
  int width = 0, height = 0;
  FrameFormat format = FrameFormat::Png;
  std::vector<uint8_t> bytes; // PNG file bytes, or width*height*4 RGBA rows top to bottom
  double render_ms = 0;       // time spent rendering + encoding
};

// The error names the field, value and allowed range.
Result<void> validate_frame_params(const FrameParams& p);

struct FrameServiceOptions;  // sim_server/render/frame_service_options.hpp

// What the daemon asks for frames: FrameService renders on threads of this process,
// RenderProcess (render_process.hpp) in a child process of its own. Same contract for both.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // The Error says why not (no OSMesa, no renderer program, ...).
  virtual Result<void> start() = 0;
  virtual void stop() = 0;
  // Non-blocking and cheap for the caller (the sim thread): the world is copied, nothing more.
  // done runs exactly once per request, on a thread of the source while it runs.
  virtual void request(const World& world, const FrameOverlay& overlay, const FrameParams& params,
                       std::function<void(FrameResult)> done) = 0;
  // Requests waiting (STATUS frame_queue_depth).
  virtual size_t queue_depth() const = 0;
};

class FrameService : public FrameSource {
 public:
  explicit FrameService(const Track& track);
  FrameService(const Track& track, const FrameServiceOptions& options);
  ~FrameService() override;
  // Creates the OSMesa context and compiles shaders on the render thread. The Error says why
  // not (no OSMesa, context creation failed, shader error).
  Result<void> start() override;
  void stop() override;
  // Non-blocking; the world is copied. done runs on a render-side thread, never the caller's
  // (the render thread, or the PNG encoding thread when pipelined; refusals too: invalid
  // params, queue full); only when the service is not running does it run here.
  void request(const World& world, const FrameOverlay& overlay, const FrameParams& params,
               std::function<void(FrameResult)> done) override;
  size_t queue_depth() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tunesim
