#include "sim_server/render/gl_program.hpp"

#include <vector>

#include "sim_server/render/shader_sources.hpp"

namespace tunesim {

namespace {

Result<void> compile(const GlApi& gl, GLenum kind, const char* file, GLuint* out) {
  const char* text = shader_source(file);
  if (!text) return Error{std::string("shader file not embedded: ") + file, "shader", file, ""};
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
    return Error{std::string("shader ") + file + " failed to compile: " + log.data(), "shader", file, ""};
  }
  *out = s;
  return {};
}

}  // namespace

Result<void> GlProgram::build(const GlApi& gl, const char* vertex_file, const char* fragment_file) {
  GLuint vs = 0, fs = 0;
  if (auto r = compile(gl, GL_VERTEX_SHADER, vertex_file, &vs); !r) return r;
  if (auto r = compile(gl, GL_FRAGMENT_SHADER, fragment_file, &fs); !r) {
    gl.DeleteShader(vs);
    return r;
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
    const std::string files = std::string(vertex_file) + " + " + fragment_file;
    return Error{"program " + files + " failed to link: " + log.data(), "program", files, ""};
  }
  id_ = p;
  return {};
}

void GlProgram::destroy(const GlApi& gl) {
  if (id_) gl.DeleteProgram(id_);
  id_ = 0;
}

}  // namespace tunesim
