#pragma once
// An OSMesa GL core-profile context with a tiny OSMesa colour buffer (all drawing goes to
// framebuffer objects). Used from one thread: the one that called create().
#include <string>
#include <vector>

#include "sim_server/render/gl_api.hpp"
#include "sim_server/util/result.hpp"

namespace tunesim {

struct GlContextOptions {
  int gl_major = 3;            // requested core profile version
  int gl_minor = 3;
  std::string osmesa_library;  // empty: libOSMesa.so.8, then libOSMesa.so
};

class GlContext {
 public:
  GlContext() = default;
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  // Loads OSMesa, creates the context, makes it current and loads GL. The Error says why not.
  Result<void> create(const GlContextOptions& options);
  // Makes the context current on the calling thread. False if not created or it failed.
  bool make_current();
  bool valid() const { return context_ != nullptr; }
  const GlApi& gl() const { return gl_; }
  // "GL_VERSION; GL_RENDERER", for logs.
  std::string description() const;

 private:
  const OsMesaApi* osmesa_ = nullptr;
  void* context_ = nullptr;
  std::vector<unsigned char> buffer_;  // 16 x 16 RGBA OSMesa buffer
  GlApi gl_;
};

}  // namespace tunesim
