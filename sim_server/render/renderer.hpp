#pragma once
// Synchronous offscreen renderer: owns an OSMesa GL context (current on the thread that called
// init(), which must be the only thread using it) and draws one World per render() call:
// sky (cube map, cached), track / ground, blockers, debug shapes, HUD; then reads back,
// flips to top-to-bottom rows and encodes. FrameService drives one on its render thread.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sim_server/render/frame_service.hpp"
#include "sim_server/render/gl_context.hpp"
#include "sim_server/render/png_codec.hpp"
#include "sim_server/render/scene_geometry.hpp"
#include "sim_server/render/sky_params.hpp"

namespace tunesim {

struct RendererOptions {
  GlContextOptions context;
  SkyParams sky;
  PngEncodeOptions png;
  double fog_distance_m = 300;  // distance at which fog reaches 1 - 1/e
  bool profile_phases = false;  // glFinish after each phase and time it (slower; for benches)
};

// Milliseconds per phase of the last render() when profile_phases is set.
struct RenderPhaseTimes {
  double shapes_ms = 0;    // opaque debug shapes and blockers (incl. set-up, sky cube redraw)
  double surface_ms = 0;   // ground and track
  double sky_ms = 0;       // lines + sky background
  double translucent_ms = 0;  // chassis
  double readback_ms = 0;  // glReadPixels + flip (+ HUD, copy)
  double encode_ms = 0;    // PNG (render() only)
};

class Renderer {
 public:
  explicit Renderer(RendererOptions options = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Creates the context, compiles the shaders, uploads the primitive meshes. The Error says why
  // not (no OSMesa, context creation failed, shader error).
  Result<void> init();
  bool ready() const;
  std::string gl_description() const;

  // Uploads the static scene (track, ground, blockers). Without one, only the sky is drawn.
  void set_scene(const SceneGeometry& geometry);
  // Validated; the cube map is redrawn at the next frame only if the parameters changed.
  Result<void> set_sky(const SkyParams& sky);
  const SkyParams& sky() const;
  uint64_t sky_renders() const;  // times the cube map was drawn
  const RenderPhaseTimes& last_phase_times() const { return phases_; }

  // Draws, reads back and encodes as params.format asks.
  FrameResult render(const World& world, const FrameOverlay& overlay, const FrameParams& params);
  // The drawing half of render(): bytes are RGBA rows with the HUD (format RawRgba) whatever
  // params.format says; encode_frame() finishes it, possibly on another thread.
  // buffer: where the pixels go (its capacity is reused: a buffer that held a frame of this size
  // needs no allocation and no page faults); it becomes the result's bytes.
  FrameResult render_pixels(const World& world, const FrameOverlay& overlay, const FrameParams& params,
                            std::vector<uint8_t> buffer = {});
  // Encodes a render_pixels() result as format (PNG); adds the time to render_ms. On failure
  // r.ok is false and r.error says why.
  // spare_rgba, if given, receives the RGBA buffer that the PNG bytes replaced (for the next
  // render_pixels()).
  static void encode_frame(FrameResult& r, FrameFormat format, const PngEncodeOptions& png,
                           std::vector<uint8_t>* spare_rgba = nullptr);
  const RendererOptions& options() const { return options_; }

 private:
  struct Gpu;
  RendererOptions options_;
  std::unique_ptr<Gpu> gpu_;
  std::unique_ptr<SceneGeometry> scene_;
  Result<void> init_ = error("renderer not initialised");
  RenderPhaseTimes phases_;
  std::vector<uint8_t> spare_rgba_;  // render(): the last frame's RGBA buffer, drawn into next
};

}  // namespace tunesim
