# Replay: snapshots, history, CRC-verified replay, desync localisation, replay files.
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/build_fingerprint.hpp.in
  ${CMAKE_CURRENT_BINARY_DIR}/generated/sim_server/replay/build_fingerprint.hpp @ONLY)
file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(tunesim_replay STATIC ${_srcs})
target_include_directories(tunesim_replay PUBLIC ${CMAKE_SOURCE_DIR}
  PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(tunesim_replay PUBLIC tunesim_core ZLIB::ZLIB)

# tunesim-replay: offline verify / info of replay files (links the track loader).
add_executable(tunesim-replay ${CMAKE_CURRENT_SOURCE_DIR}/tool/main.cpp)
target_link_libraries(tunesim-replay PRIVATE tunesim_replay tunesim_config CLI11::CLI11 nlohmann_json::nlohmann_json)
# tunesim-replay export: MCAP for Foxglove / PlotJuggler, with the daemon's STATE / EVENTS
# builders and the renderer (not in the fuzz and probe builds, which have neither).
if(TARGET tunesim_mcap)
  target_sources(tunesim-replay PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tool/mcap_export.cpp)
  target_link_libraries(tunesim-replay PRIVATE tunesim_mcap tunesim_app)
  target_compile_definitions(tunesim-replay PRIVATE TUNESIM_REPLAY_HAS_EXPORT=1)
endif()
