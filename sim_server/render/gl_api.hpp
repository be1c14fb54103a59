#pragma once
// OpenGL core-profile entry points, loaded at run time from libOSMesa through
// OSMesaGetProcAddress, so a machine without OSMesa still runs (frames then fail cleanly).
#include <GL/glcorearb.h>

#include <string>

#include "sim_server/util/result.hpp"

namespace tunesim {

#define TUNESIM_GL_FUNCTIONS(X)                                                          \
  X(PFNGLGETSTRINGPROC, GetString) X(PFNGLGETINTEGERVPROC, GetIntegerv)                  \
  X(PFNGLGETFLOATVPROC, GetFloatv) X(PFNGLGETERRORPROC, GetError)                        \
  X(PFNGLVIEWPORTPROC, Viewport) X(PFNGLCLEARCOLORPROC, ClearColor) X(PFNGLCLEARPROC, Clear) \
  X(PFNGLENABLEPROC, Enable) X(PFNGLDISABLEPROC, Disable) X(PFNGLDEPTHFUNCPROC, DepthFunc)  \
  X(PFNGLDEPTHMASKPROC, DepthMask) X(PFNGLBLENDFUNCSEPARATEPROC, BlendFuncSeparate)                       \
  X(PFNGLCULLFACEPROC, CullFace) X(PFNGLLINEWIDTHPROC, LineWidth) X(PFNGLFINISHPROC, Finish) \
  X(PFNGLREADPIXELSPROC, ReadPixels) X(PFNGLPIXELSTOREIPROC, PixelStorei)                 \
  X(PFNGLPOLYGONOFFSETPROC, PolygonOffset)                                              \
  X(PFNGLCREATESHADERPROC, CreateShader) X(PFNGLSHADERSOURCEPROC, ShaderSource)           \
  X(PFNGLCOMPILESHADERPROC, CompileShader) X(PFNGLGETSHADERIVPROC, GetShaderiv)           \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog) X(PFNGLDELETESHADERPROC, DeleteShader)   \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram) X(PFNGLATTACHSHADERPROC, AttachShader)         \
  X(PFNGLLINKPROGRAMPROC, LinkProgram) X(PFNGLGETPROGRAMIVPROC, GetProgramiv)             \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog) X(PFNGLDELETEPROGRAMPROC, DeleteProgram) \
  X(PFNGLUSEPROGRAMPROC, UseProgram) X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)   \
  X(PFNGLUNIFORM1IPROC, Uniform1i) X(PFNGLUNIFORM1FPROC, Uniform1f)                       \
  X(PFNGLUNIFORM2FPROC, Uniform2f) X(PFNGLUNIFORM3FPROC, Uniform3f)                       \
  X(PFNGLUNIFORM4FPROC, Uniform4f) X(PFNGLUNIFORMMATRIX3FVPROC, UniformMatrix3fv)         \
  X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)                                        \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays) X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray) \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays) X(PFNGLGENBUFFERSPROC, GenBuffers)   \
  X(PFNGLBINDBUFFERPROC, BindBuffer) X(PFNGLBUFFERDATAPROC, BufferData)                   \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                                              \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)                          \
  X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                                  \
  X(PFNGLVERTEXATTRIBDIVISORPROC, VertexAttribDivisor) X(PFNGLDRAWARRAYSPROC, DrawArrays) \
  X(PFNGLDRAWELEMENTSPROC, DrawElements)                                                \
  X(PFNGLDRAWELEMENTSINSTANCEDPROC, DrawElementsInstanced)                              \
  X(PFNGLGENTEXTURESPROC, GenTextures) X(PFNGLBINDTEXTUREPROC, BindTexture)               \
  X(PFNGLTEXIMAGE2DPROC, TexImage2D) X(PFNGLTEXPARAMETERIPROC, TexParameteri)             \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures) X(PFNGLACTIVETEXTUREPROC, ActiveTexture)     \
  X(PFNGLGENERATEMIPMAPPROC, GenerateMipmap)                                            \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers) X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer) \
  X(PFNGLFRAMEBUFFERTEXTURE2DPROC, FramebufferTexture2D)                                \
  X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)                          \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)                            \
  X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)                                    \
  X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers) X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer) \
  X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage)                                  \
  X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers) X(PFNGLREADBUFFERPROC, ReadBuffer)

// Function table; members are the GL names without the "gl" prefix (gl.Clear(...)).
struct GlApi {
#define TUNESIM_GL_MEMBER(type, name) type name = nullptr;
  TUNESIM_GL_FUNCTIONS(TUNESIM_GL_MEMBER)
#undef TUNESIM_GL_MEMBER
};

// The OSMesa entry points (opaque handles so callers need not include GL/osmesa.h).
struct OsMesaApi {
  void* library = nullptr;  // dlopen handle
  void* (*create_context_attribs)(const int* attribs, void* share) = nullptr;
  unsigned char (*make_current)(void* ctx, void* buffer, unsigned type, int width, int height) = nullptr;
  void (*destroy_context)(void* ctx) = nullptr;
  void (*(*get_proc_address)(const char* name))() = nullptr;
};

// Loads libOSMesa (library_name, or the default libOSMesa.so.8 / libOSMesa.so when empty) once
// per process. The Error says why it failed (library or symbol missing; field: the library).
Result<void> load_osmesa(const std::string& library_name, const OsMesaApi** api);
// Resolves every GL entry point; call with a context current. The Error names the missing
// functions.
Result<void> load_gl_functions(const OsMesaApi& osmesa, GlApi* gl);

}  // namespace tunesim
