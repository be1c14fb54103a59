#include "sim_server/render/gl_program.hpp"

#include <vector>

#include "sim_server/render/shader_sources.hpp"

namespace tunesim {

namespace {

std::string compile(const GlApi& gl, GLenum kind, const char* file, GLuint* out) {
  const char* text = shader_source(file);
  if (!text) return std::string("shader file not embedded: ") + file;
  GLuint s = gl.CreateShader(kind);
  gl.ShaderSource(s, 1, &text, nullptr);
  gl.CompileShader(s);
  GLint ok = 0;
  gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    GLint len = 0;
    gl.GetShaderiv(s, GL_INFO_LOG_LENGTH, &len);
    std::vector<char> log(static_cast<size_t>(len > 1 ? len : 1), '\0');
    gl.GetShaderInfoLog(s, static_cast<GLsizei>(log.size()), nullptr, log.data());
    gl.DeleteShader(s);
    return std::string("shader ") + file + " failed to compile: " + log.data();
  }
  *out = s;
  return {};
}

}  // namespace

std::string GlProgram::build(const GlApi& gl, const char* vertex_file, const char* fragment_file) {
  GLuint vs = 0, fs = 0;
  if (std::string e = compile(gl, GL_VERTEX_SHADER, vertex_file, &vs); !e.empty()) return e;
  if (std::string e = compile(gl, GL_FRAGMENT_SHADER, fragment_file, &fs); !e.empty()) {
    gl.DeleteShader(vs);
    return e;
  }
  GLuint p = gl.CreateProgram();
  gl.AttachShader(p, vs);
  gl.AttachShader(p, fs);
  gl.LinkProgram(p);
  gl.DeleteShader(vs);
  gl.DeleteShader(fs);
  GLint ok = 0;
  gl.GetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint len = 0;
    gl.GetProgramiv(p, GL_INFO_LOG_LENGTH, &len);
    std::vector<char> log(static_cast<size_t>(len > 1 ? len : 1), '\0');
    gl.GetProgramInfoLog(p, static_cast<GLsizei>(log.size()), nullptr, log.data());
    gl.DeleteProgram(p);
    return std::string("program ") + vertex_file + " + " + fragment_file + " failed to link: " + log.data();
  }
  id_ = p;
  return {};
}

void GlProgram::destroy(const GlApi& gl) {
  if (id_) gl.DeleteProgram(id_);
  id_ = 0;
}

}  // namespace tunesim
