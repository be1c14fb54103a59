#pragma once
// The GLSL sources of shaders/*.glsl, embedded at build time (see embed_shaders.cmake).
#include <string_view>

namespace tunesim {

// Text of the shader file with this name (e.g. "sky_cube.frag.glsl"), or nullptr if unknown.
const char* shader_source(std::string_view file_name);

}  // namespace tunesim
