#include "sim_server/render/renderer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstring>

#include "sim_server/render/camera.hpp"
#include "sim_server/render/debug_scene.hpp"
#include "sim_server/render/gl_program.hpp"
#include "sim_server/render/hud.hpp"
#include "sim_server/render/primitive_meshes.hpp"

namespace tunesim {

namespace {

constexpr double kNearM = 0.1;
constexpr double kFarM = 4000.0;
const float kLightDir[3] = {0.3457f, 0.2469f, 0.9053f};  // normalised (0.35, 0.25, 0.9)

struct GpuMesh {
  GLuint vao = 0, vbo = 0, ibo = 0, instances = 0;
  GLsizei index_count = 0;
};

// Face texel (x, y, 1) -> world direction, column-major, for GL_TEXTURE_CUBE_MAP_POSITIVE_X + i.
const float kCubeFaces[6][9] = {
    {0, 0, -1, 0, -1, 0, 1, 0, 0},   // +X: (1, -y, -x)
    {0, 0, 1, 0, -1, 0, -1, 0, 0},   // -X: (-1, -y, x)
    {1, 0, 0, 0, 0, 1, 0, 1, 0},     // +Y: (x, 1, y)
    {1, 0, 0, 0, 0, -1, 0, -1, 0},   // -Y: (x, -1, -y)
    {1, 0, 0, 0, -1, 0, 0, 0, 1},    // +Z: (x, -y, 1)
    {-1, 0, 0, 0, -1, 0, 0, 0, -1},  // -Z: (-x, -y, -1)
};

}  // namespace

struct Renderer::Gpu {
  GlContext context;
  GlProgram sky_cube, sky_background, surface, solid, line;
  GLuint empty_vao = 0;
  GLuint sky_texture = 0, sky_fbo = 0;
  int sky_face_px = 0;
  SkyParams sky;
  bool sky_dirty = true;
  uint64_t sky_renders = 0;
  GpuMesh track, ground, box, cylinder, sphere, lines;
  GLuint frame_fbo = 0, frame_color = 0, frame_depth = 0;
  int frame_w = 0, frame_h = 0;
  float line_width_max = 1;
  std::vector<uint8_t> readback;  // bottom-to-top rows from glReadPixels

  const GlApi& gl() const { return context.gl(); }
};

Renderer::Renderer(RendererOptions options) : options_(std::move(options)) {}

Renderer::~Renderer() {
  if (!gpu_) return;
  // Deleting the context frees every GL object it owns.
  gpu_->context.make_current();
}

bool Renderer::ready() const { return gpu_ && init_.ok(); }

std::string Renderer::gl_description() const { return gpu_ ? gpu_->context.description() : "no context"; }

const SkyParams& Renderer::sky() const { return gpu_ ? gpu_->sky : options_.sky; }

uint64_t Renderer::sky_renders() const { return gpu_ ? gpu_->sky_renders : 0; }

namespace {

void upload_primitive(const GlApi& gl, const PrimitiveMesh& m, GpuMesh* out) {
  gl.GenVertexArrays(1, &out->vao);
  gl.BindVertexArray(out->vao);
  gl.GenBuffers(1, &out->vbo);
  gl.BindBuffer(GL_ARRAY_BUFFER, out->vbo);
  gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(m.vertices.size() * sizeof(float)), m.vertices.data(),
                GL_STATIC_DRAW);
  gl.EnableVertexAttribArray(0);
  gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
  gl.EnableVertexAttribArray(1);
  gl.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), reinterpret_cast<void*>(3 * sizeof(float)));
  gl.GenBuffers(1, &out->ibo);
  gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, out->ibo);
  gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(m.indices.size() * sizeof(uint32_t)),
                m.indices.data(), GL_STATIC_DRAW);
  out->index_count = static_cast<GLsizei>(m.indices.size());
  gl.GenBuffers(1, &out->instances);
  gl.BindBuffer(GL_ARRAY_BUFFER, out->instances);
  const GLsizei stride = sizeof(SolidInstance);
  for (int c = 0; c < 4; ++c) {
    gl.EnableVertexAttribArray(2 + c);
    gl.VertexAttribPointer(2 + c, 4, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(c * 4 * sizeof(float)));
    gl.VertexAttribDivisor(2 + c, 1);
  }
  gl.EnableVertexAttribArray(6);
  gl.VertexAttribPointer(6, 4, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(16 * sizeof(float)));
  gl.VertexAttribDivisor(6, 1);
  gl.EnableVertexAttribArray(7);
  gl.VertexAttribPointer(7, 1, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(20 * sizeof(float)));
  gl.VertexAttribDivisor(7, 1);
  gl.BindVertexArray(0);
}

void upload_surface(const GlApi& gl, const SurfaceMesh& m, GpuMesh* out) {
  if (!out->vao) {
    gl.GenVertexArrays(1, &out->vao);
    gl.GenBuffers(1, &out->vbo);
    gl.GenBuffers(1, &out->ibo);
  }
  gl.BindVertexArray(out->vao);
  gl.BindBuffer(GL_ARRAY_BUFFER, out->vbo);
  gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(m.vertices.size() * sizeof(SurfaceVertex)),
                m.vertices.data(), GL_STATIC_DRAW);
  const GLsizei stride = sizeof(SurfaceVertex);
  gl.EnableVertexAttribArray(0);
  gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(SurfaceVertex, position)));
  gl.EnableVertexAttribArray(1);
  gl.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(SurfaceVertex, normal)));
  gl.EnableVertexAttribArray(2);
  gl.VertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(SurfaceVertex, uv)));
  gl.EnableVertexAttribArray(3);
  gl.VertexAttribPointer(3, 1, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(SurfaceVertex, bump_m)));
  gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, out->ibo);
  gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(m.indices.size() * sizeof(uint32_t)),
                m.indices.data(), GL_STATIC_DRAW);
  out->index_count = static_cast<GLsizei>(m.indices.size());
  gl.BindVertexArray(0);
}

void upload_line_vao(const GlApi& gl, GpuMesh* out) {
  gl.GenVertexArrays(1, &out->vao);
  gl.BindVertexArray(out->vao);
  gl.GenBuffers(1, &out->vbo);
  gl.BindBuffer(GL_ARRAY_BUFFER, out->vbo);
  gl.EnableVertexAttribArray(0);
  gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(LineVertex), nullptr);
  gl.EnableVertexAttribArray(1);
  gl.VertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, sizeof(LineVertex), reinterpret_cast<void*>(3 * sizeof(float)));
  gl.BindVertexArray(0);
}

void set_matrix(const GlApi& gl, const GlProgram& p, const char* name, const Eigen::Matrix4f& m) {
  gl.UniformMatrix4fv(p.uniform(gl, name), 1, GL_FALSE, m.data());
}

std::string gl_error_text(GLenum e) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "OpenGL error 0x%04x", static_cast<unsigned>(e));
  return buf;
}

}  // namespace

Result<void> Renderer::init() {
  if (gpu_) return init_;
  if (auto r = validate_sky_params(options_.sky); !r) return init_ = r;
  gpu_ = std::make_unique<Gpu>();
  Gpu& g = *gpu_;
  if (auto r = g.context.create(options_.context); !r) return init_ = r;
  const GlApi& gl = g.gl();
  struct ProgramSpec {
    GlProgram* program;
    const char* vs;
    const char* fs;
  };
  const ProgramSpec specs[] = {
      {&g.sky_cube, "fullscreen.vert.glsl", "sky_cube.frag.glsl"},
      {&g.sky_background, "fullscreen.vert.glsl", "sky_background.frag.glsl"},
      {&g.surface, "surface.vert.glsl", "surface.frag.glsl"},
      {&g.solid, "solid.vert.glsl", "solid.frag.glsl"},
      {&g.line, "line.vert.glsl", "line.frag.glsl"},
  };
  for (const auto& s : specs)
    if (auto r = s.program->build(gl, s.vs, s.fs); !r) return init_ = r;

  gl.GenVertexArrays(1, &g.empty_vao);
  upload_primitive(gl, make_unit_box(), &g.box);
  upload_primitive(gl, make_unit_cylinder(), &g.cylinder);
  upload_primitive(gl, make_unit_sphere(), &g.sphere);
  upload_line_vao(gl, &g.lines);
  GLfloat widths[2] = {1, 1};
  gl.GetFloatv(GL_ALIASED_LINE_WIDTH_RANGE, widths);
  g.line_width_max = widths[1];
  g.sky = options_.sky;
  g.sky_dirty = true;
  gl.Enable(GL_TEXTURE_CUBE_MAP_SEAMLESS);
  if (GLenum e = gl.GetError(); e != GL_NO_ERROR) return init_ = error(gl_error_text(e) + " during renderer set-up");
  init_ = {};
  return init_;
}

void Renderer::set_scene(const SceneGeometry& geometry) {
  scene_ = std::make_unique<SceneGeometry>();
  scene_->flat_plane = geometry.flat_plane;
  scene_->half_width_m = geometry.half_width_m;
  scene_->bollards = geometry.bollards;
  scene_->walls = geometry.walls;
  scene_->centre_m = geometry.centre_m;
  scene_->radius_m = geometry.radius_m;
  scene_->track = geometry.track;
  if (!ready() || !gpu_->context.make_current()) return;
  const GlApi& gl = gpu_->gl();
  upload_surface(gl, geometry.surface, &gpu_->track);
  upload_surface(gl, geometry.ground, &gpu_->ground);
}

Result<void> Renderer::set_sky(const SkyParams& sky) {
  if (auto r = validate_sky_params(sky); !r) return r;
  if (!gpu_) {
    options_.sky = sky;
    return {};
  }
  if (!(sky == gpu_->sky)) {
    gpu_->sky = sky;
    gpu_->sky_dirty = true;
  }
  return {};
}

namespace {

void render_sky_cube(const GlApi& gl, GLuint* texture, GLuint* fbo, int* face_px_now,
                     const SkyParams& sky, const GlProgram& program, GLuint empty_vao) {
  const int px = sky.face_px;
  if (!*texture || *face_px_now != px) {
    if (*texture) gl.DeleteTextures(1, texture);
    gl.GenTextures(1, texture);
    gl.BindTexture(GL_TEXTURE_CUBE_MAP, *texture);
    for (int f = 0; f < 6; ++f)
      gl.TexImage2D(GL_TEXTURE_CUBE_MAP_POSITIVE_X + f, 0, GL_RGBA8, px, px, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
    gl.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    gl.TexParameteri(GL_TEXTURE_CUBE_MAP, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
    *face_px_now = px;
  }
  if (!*fbo) gl.GenFramebuffers(1, fbo);
  gl.BindFramebuffer(GL_FRAMEBUFFER, *fbo);
  gl.Viewport(0, 0, px, px);
  gl.Disable(GL_DEPTH_TEST);
  gl.Disable(GL_BLEND);
  gl.UseProgram(program.id());
  const Vec3 sun = sun_direction(sky);
  gl.Uniform3f(program.uniform(gl, "u_sun_dir"), static_cast<float>(sun.x()), static_cast<float>(sun.y()),
               static_cast<float>(sun.z()));
  gl.Uniform1f(program.uniform(gl, "u_sun_radius"), static_cast<float>(sky.sun_angular_radius_rad));
  gl.Uniform1f(program.uniform(gl, "u_star_density"), static_cast<float>(sky.star_density));
  gl.Uniform1f(program.uniform(gl, "u_cloud_cover"), static_cast<float>(sky.cloud_cover));
  gl.Uniform1f(program.uniform(gl, "u_seed"), static_cast<float>(sky.seed % 100000u));
  gl.BindVertexArray(empty_vao);
  for (int f = 0; f < 6; ++f) {
    gl.FramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_CUBE_MAP_POSITIVE_X + f, *texture, 0);
    gl.UniformMatrix3fv(program.uniform(gl, "u_face"), 1, GL_FALSE, kCubeFaces[f]);
    gl.DrawArrays(GL_TRIANGLES, 0, 3);
  }
  gl.BindVertexArray(0);
}

bool ensure_frame_fbo(const GlApi& gl, GLuint* fbo, GLuint* color, GLuint* depth, int* w_now, int* h_now, int w,
                      int h) {
  if (*fbo && *w_now == w && *h_now == h) return true;
  if (!*fbo) {
    gl.GenFramebuffers(1, fbo);
    gl.GenRenderbuffers(1, color);
    gl.GenRenderbuffers(1, depth);
  }
  gl.BindRenderbuffer(GL_RENDERBUFFER, *color);
  gl.RenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
  gl.BindRenderbuffer(GL_RENDERBUFFER, *depth);
  gl.RenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
  gl.BindFramebuffer(GL_FRAMEBUFFER, *fbo);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, *color);
  gl.FramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, *depth);
  *w_now = w;
  *h_now = h;
  return gl.CheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
}

void draw_instances(const GlApi& gl, const GpuMesh& mesh, const std::vector<SolidInstance>& instances) {
  if (instances.empty()) return;
  gl.BindVertexArray(mesh.vao);
  gl.BindBuffer(GL_ARRAY_BUFFER, mesh.instances);
  gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(instances.size() * sizeof(SolidInstance)), instances.data(),
                GL_STREAM_DRAW);
  gl.DrawElementsInstanced(GL_TRIANGLES, mesh.index_count, GL_UNSIGNED_INT, nullptr,
                           static_cast<GLsizei>(instances.size()));
}

void draw_lines(const GlApi& gl, const GpuMesh& mesh, const std::vector<LineVertex>& vertices, float width) {
  if (vertices.empty()) return;
  gl.LineWidth(width);
  gl.BindVertexArray(mesh.vao);
  gl.BindBuffer(GL_ARRAY_BUFFER, mesh.vbo);
  gl.BufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(LineVertex)), vertices.data(),
                GL_STREAM_DRAW);
  gl.DrawArrays(GL_LINES, 0, static_cast<GLsizei>(vertices.size()));
}

}  // namespace

FrameResult Renderer::render_pixels(const World& world, const FrameOverlay& overlay, const FrameParams& params,
                                    std::vector<uint8_t> buffer) {
  const auto t0 = std::chrono::steady_clock::now();
  FrameResult r;
  r.tick = world.tick;
  r.format = params.format;
  if (auto v = validate_frame_params(params); !v) {
    r.error = v.error().message;
    return r;
  }
  if (!ready()) {
    r.error = "renderer unavailable: " + init_.message();
    return r;
  }
  Gpu& g = *gpu_;
  if (!g.context.make_current()) {
    r.error = "OSMesaMakeCurrent failed";
    return r;
  }
  const GlApi& gl = g.gl();
  const int w = params.width, h = params.height;
  auto mark = std::chrono::steady_clock::now();
  auto phase = [&](double* ms) {
    if (!options_.profile_phases) return;
    gl.Finish();
    const auto now = std::chrono::steady_clock::now();
    *ms = std::chrono::duration<double, std::milli>(now - mark).count();
    mark = now;
  };
  while (gl.GetError() != GL_NO_ERROR) {
  }

  if (g.sky_dirty) {
    render_sky_cube(gl, &g.sky_texture, &g.sky_fbo, &g.sky_face_px, g.sky, g.sky_cube, g.empty_vao);
    g.sky_dirty = false;
    ++g.sky_renders;
  }
  if (!ensure_frame_fbo(gl, &g.frame_fbo, &g.frame_color, &g.frame_depth, &g.frame_w, &g.frame_h, w, h)) {
    r.error = "framebuffer of " + std::to_string(w) + "x" + std::to_string(h) + " is incomplete";
    return r;
  }
  gl.BindFramebuffer(GL_FRAMEBUFFER, g.frame_fbo);
  gl.Viewport(0, 0, w, h);
  gl.DepthMask(GL_TRUE);
  gl.ClearColor(0, 0, 0, 1);
  gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

  const CameraPose pose = camera_pose(params, world, scene_ ? scene_->track.get() : nullptr);
  const Eigen::Matrix4f view = look_at(pose);
  const Eigen::Matrix4f proj = perspective(pose.fov_y_rad, static_cast<double>(w) / h, kNearM, kFarM);
  const Eigen::Matrix4f view_proj = proj * view;
  Eigen::Matrix4f rotation = view;
  rotation.block<3, 1>(0, 3).setZero();
  const Eigen::Matrix4f inv_rot_proj = (proj * rotation).inverse();
  const float eye[3] = {static_cast<float>(pose.eye_m.x()), static_cast<float>(pose.eye_m.y()),
                        static_cast<float>(pose.eye_m.z())};

  gl.ActiveTexture(GL_TEXTURE0);
  gl.BindTexture(GL_TEXTURE_CUBE_MAP, g.sky_texture);

  gl.Enable(GL_DEPTH_TEST);
  gl.DepthFunc(GL_LESS);
  gl.DepthMask(GL_TRUE);

  // Opaque geometry near to far (early depth rejection), the sky last on the far plane.
  // Debug shapes and blockers first.
  static const SceneGeometry kNoScene;
  const DebugScene shapes = build_debug_scene(world, scene_ ? *scene_ : kNoScene, pose.eye_m);
  gl.UseProgram(g.solid.id());
  set_matrix(gl, g.solid, "u_view_proj", view_proj);
  gl.Uniform3f(g.solid.uniform(gl, "u_light_dir"), kLightDir[0], kLightDir[1], kLightDir[2]);
  draw_instances(gl, g.box, shapes.boxes);
  draw_instances(gl, g.cylinder, shapes.cylinders);
  draw_instances(gl, g.sphere, shapes.spheres);

  phase(&phases_.shapes_ms);

  // Track surface, then the ground under it.
  if (scene_) {
    gl.UseProgram(g.surface.id());
    set_matrix(gl, g.surface, "u_view_proj", view_proj);
    gl.Uniform3f(g.surface.uniform(gl, "u_eye_m"), eye[0], eye[1], eye[2]);
    gl.Uniform3f(g.surface.uniform(gl, "u_light_dir"), kLightDir[0], kLightDir[1], kLightDir[2]);
    gl.Uniform1f(g.surface.uniform(gl, "u_fog_distance_m"), static_cast<float>(options_.fog_distance_m));
    gl.Uniform1f(g.surface.uniform(gl, "u_half_width_m"), static_cast<float>(scene_->half_width_m));
    const Vec3 sun = sun_direction(g.sky);
    const double sun_xy = std::max(1e-9, std::hypot(sun.x(), sun.y()));
    gl.Uniform2f(g.surface.uniform(gl, "u_sun_dir_xy"), static_cast<float>(sun.x() / sun_xy),
                 static_cast<float>(sun.y() / sun_xy));
    if (g.track.index_count > 0) {
      gl.Uniform1i(g.surface.uniform(gl, "u_mode"), scene_->flat_plane ? 1 : 0);
      gl.BindVertexArray(g.track.vao);
      gl.DrawElements(GL_TRIANGLES, g.track.index_count, GL_UNSIGNED_INT, nullptr);
    }
    if (g.ground.index_count > 0) {
      gl.Uniform1i(g.surface.uniform(gl, "u_mode"), 2);
      gl.BindVertexArray(g.ground.vao);
      gl.DrawElements(GL_TRIANGLES, g.ground.index_count, GL_UNSIGNED_INT, nullptr);
    }
  }

  phase(&phases_.surface_ms);

  const float line_scale = std::max(1.0f, static_cast<float>(h) / 360.0f);
  gl.UseProgram(g.line.id());
  set_matrix(gl, g.line, "u_view_proj", view_proj);
  draw_lines(gl, g.lines, shapes.trail_lines, std::min(g.line_width_max, 3.0f * line_scale));
  gl.LineWidth(1.0f);

  // Sky where nothing was drawn.
  gl.DepthFunc(GL_LEQUAL);
  gl.DepthMask(GL_FALSE);
  gl.UseProgram(g.sky_background.id());
  set_matrix(gl, g.sky_background, "u_inv_rotation_projection", inv_rot_proj);
  gl.Uniform1i(g.sky_background.uniform(gl, "u_sky"), 0);
  gl.BindVertexArray(g.empty_vao);
  gl.DrawArrays(GL_TRIANGLES, 0, 3);

  gl.DepthFunc(GL_LESS);
  phase(&phases_.sky_ms);

  // Translucent chassis: back faces, then front faces, blended, no depth writes.
  gl.UseProgram(g.solid.id());
  gl.Enable(GL_BLEND);
  gl.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ZERO, GL_ONE);  // alpha stays 1
  gl.DepthMask(GL_FALSE);
  gl.Enable(GL_CULL_FACE);
  gl.CullFace(GL_FRONT);
  draw_instances(gl, g.box, shapes.translucent_boxes);
  gl.CullFace(GL_BACK);
  draw_instances(gl, g.box, shapes.translucent_boxes);
  gl.Disable(GL_CULL_FACE);
  gl.Disable(GL_BLEND);
  gl.DepthMask(GL_TRUE);
  // Contact points and normals on top of everything: they sit under the wheels.
  gl.Disable(GL_DEPTH_TEST);
  draw_instances(gl, g.sphere, shapes.overlay_spheres);
  gl.UseProgram(g.line.id());
  draw_lines(gl, g.lines, shapes.normal_lines, std::min(g.line_width_max, 3.0f * line_scale));
  gl.LineWidth(1.0f);
  gl.Enable(GL_DEPTH_TEST);
  gl.BindVertexArray(0);
  phase(&phases_.translucent_ms);

  // Read back (bottom-to-top) and flip into top-to-bottom rows.
  const size_t row_bytes = static_cast<size_t>(w) * 4;
  g.readback.resize(row_bytes * h);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
  gl.ReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, g.readback.data());
  if (GLenum e = gl.GetError(); e != GL_NO_ERROR) {
    r.error = gl_error_text(e) + " while rendering";
    return r;
  }
  std::vector<uint8_t>& rgba = buffer;  // the caller's buffer, reused across frames: no page faults per frame
  rgba.resize(row_bytes * h);
  for (int y = 0; y < h; ++y)
    std::memcpy(rgba.data() + static_cast<size_t>(y) * row_bytes,
                g.readback.data() + static_cast<size_t>(h - 1 - y) * row_bytes, row_bytes);

  // The sky is never black: an all-black frame means rendering silently failed.
  bool any_lit = false;
  for (size_t i = 0; i < rgba.size() && !any_lit; i += 4 * 61) any_lit = rgba[i] | rgba[i + 1] | rgba[i + 2];
  if (!any_lit) {
    r.error = "rendered frame is entirely black (OSMesa rendering failed)";
    return r;
  }
  phase(&phases_.readback_ms);
  if (params.hud) draw_hud(rgba, w, h, world, overlay);
  if (params.legend) draw_legend(rgba, w, h);

  r.width = w;
  r.height = h;
  r.format = FrameFormat::RawRgba;
  r.bytes = std::move(rgba);
  r.ok = true;
  r.render_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

void Renderer::encode_frame(FrameResult& r, FrameFormat format, const PngEncodeOptions& png,
                            std::vector<uint8_t>* spare_rgba) {
  if (!r.ok || format == FrameFormat::RawRgba || r.format != FrameFormat::RawRgba) return;
  const auto t0 = std::chrono::steady_clock::now();
  Result<std::vector<uint8_t>> bytes = encode_png(r.bytes.data(), r.width, r.height, png);
  if (spare_rgba) spare_rgba->swap(r.bytes);
  if (auto* e = bytes.if_error()) {
    r.ok = false;
    r.error = e->message;
    r.bytes.clear();
    return;
  }
  r.bytes = std::move(*bytes);
  r.format = FrameFormat::Png;
  r.render_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

FrameResult Renderer::render(const World& world, const FrameOverlay& overlay, const FrameParams& params) {
  FrameResult r = render_pixels(world, overlay, params, std::move(spare_rgba_));
  const auto t0 = std::chrono::steady_clock::now();
  spare_rgba_.clear();
  encode_frame(r, params.format, options_.png, &spare_rgba_);
  if (options_.profile_phases)
    phases_.encode_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace tunesim
