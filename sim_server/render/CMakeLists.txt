# tunesim_render: OSMesa (loaded at run time), shaders embedded from shaders/*.glsl, libpng.
find_package(PNG REQUIRED)
find_path(TUNESIM_GL_INCLUDE_DIR GL/glcorearb.h REQUIRED)
find_path(TUNESIM_OSMESA_INCLUDE_DIR GL/osmesa.h REQUIRED)

file(GLOB _shader_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shaders/*.glsl)
list(SORT _shader_files)
string(REPLACE ";" "|" _shader_list "${_shader_files}")
set(_shader_cpp ${CMAKE_CURRENT_BINARY_DIR}/generated/shader_sources.cpp)
add_custom_command(
  OUTPUT ${_shader_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUT=${_shader_cpp} "-DSOURCES=${_shader_list}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  DEPENDS ${_shader_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  COMMENT "Embedding render shaders"
  VERBATIM)

file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(tunesim_render STATIC ${_srcs} ${_shader_cpp})
target_include_directories(tunesim_render PUBLIC ${CMAKE_SOURCE_DIR})
target_include_directories(tunesim_render PRIVATE ${TUNESIM_GL_INCLUDE_DIR} ${TUNESIM_OSMESA_INCLUDE_DIR})
target_link_libraries(tunesim_render PUBLIC tunesim_core tunesim_physics Eigen3::Eigen Threads::Threads
  PRIVATE PNG::PNG ${CMAKE_DL_LIBS})
# The world image of render_wire (replay's snapshot processors).
target_link_libraries(tunesim_render PUBLIC tunesim_replay)

# tunesim-renderer: the daemon's renderer process (render_process.hpp); no bus, no network.
add_executable(tunesim-renderer ${CMAKE_CURRENT_SOURCE_DIR}/worker/renderer_main.cpp)
target_link_libraries(tunesim-renderer PRIVATE tunesim_render tunesim_config)
