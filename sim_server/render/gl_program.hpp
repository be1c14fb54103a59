#pragma once
// A linked GLSL program built from two embedded shader files (shaders/*.glsl).
#include <string>

#include "sim_server/render/gl_api.hpp"
#include "sim_server/util/result.hpp"

namespace tunesim {

class GlProgram {
 public:
  // Compiles and links; the Error names the file (field) and holds the driver's log.
  Result<void> build(const GlApi& gl, const char* vertex_file, const char* fragment_file);
  void destroy(const GlApi& gl);
  GLuint id() const { return id_; }
  // Uniform location by name (-1 if the linker removed it).
  GLint uniform(const GlApi& gl, const char* name) const { return gl.GetUniformLocation(id_, name); }

 private:
  GLuint id_ = 0;
};

}  // namespace tunesim
