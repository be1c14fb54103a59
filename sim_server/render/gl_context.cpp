#include "sim_server/render/gl_context.hpp"

#include <GL/osmesa.h>

namespace tunesim {

namespace {
constexpr int kBufferPx = 16;
}

GlContext::~GlContext() {
  if (context_ && osmesa_) osmesa_->destroy_context(context_);
}

Result<void> GlContext::create(const GlContextOptions& options) {
  if (context_) return {};
  if (auto r = load_osmesa(options.osmesa_library, &osmesa_); !r) return r;
  const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA,
                         OSMESA_DEPTH_BITS, 24,
                         OSMESA_STENCIL_BITS, 0,
                         OSMESA_ACCUM_BITS, 0,
                         OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                         OSMESA_CONTEXT_MAJOR_VERSION, options.gl_major,
                         OSMESA_CONTEXT_MINOR_VERSION, options.gl_minor,
                         0};
  context_ = osmesa_->create_context_attribs(attribs, nullptr);
  if (!context_)
    return error("OSMesa could not create an OpenGL " + std::to_string(options.gl_major) + "." +
                 std::to_string(options.gl_minor) + " core profile context (OSMesaCreateContextAttribs failed)");
  buffer_.assign(kBufferPx * kBufferPx * 4, 0);
  if (!make_current()) {
    osmesa_->destroy_context(context_);
    context_ = nullptr;
    return error("OSMesaMakeCurrent failed for the new context");
  }
  if (auto r = load_gl_functions(*osmesa_, &gl_); !r) {
    osmesa_->destroy_context(context_);
    context_ = nullptr;
    return r;
  }
  return {};
}

bool GlContext::make_current() {
  if (!context_) return false;
  return osmesa_->make_current(context_, buffer_.data(), GL_UNSIGNED_BYTE, kBufferPx, kBufferPx) != 0;
}

std::string GlContext::description() const {
  if (!context_ || !gl_.GetString) return "no context";
  auto str = [&](GLenum e) {
    const GLubyte* s = gl_.GetString(e);
    return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
  };
  return str(GL_VERSION) + "; " + str(GL_RENDERER);
}

}  // namespace tunesim
