# The daemon build/bin/tunesim-server: library tunesim_app (everything but main) + main.cpp.
find_package(ZLIB REQUIRED GLOBAL)  # GLOBAL: tests link ZLIB::ZLIB too
file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM _srcs ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(tunesim_app STATIC ${_srcs})
target_include_directories(tunesim_app PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(tunesim_app PUBLIC
  tunesim_msgs tunesim_transport tunesim_core tunesim_physics tunesim_tuning tunesim_config tunesim_study tunesim_render
  CLI11::CLI11 nlohmann_json::nlohmann_json ZLIB::ZLIB Threads::Threads)
# The build fingerprint has spaces and ';' in it: pass it through a generated header.
string(REPLACE "\\" "\\\\" _fp "${TUNESIM_BUILD_FINGERPRINT}")
string(REPLACE "\"" "\\\"" _fp "${_fp}")
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/server_build_info.hpp
  CONTENT "#pragma once\n#define TUNESIM_BUILD_FINGERPRINT_TEXT \"${_fp}\"\n")
target_include_directories(tunesim_app PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
# Replay requests are wired when the replay system is part of the build.
target_link_libraries(tunesim_app PUBLIC tunesim_replay)

add_executable(tunesim-server ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(tunesim-server PRIVATE tunesim_app)
# Frames are drawn by tunesim-renderer, started from beside the daemon.
add_dependencies(tunesim-server tunesim-renderer)
