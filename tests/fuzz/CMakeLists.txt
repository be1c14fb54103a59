# libFuzzer harnesses (TUNESIM_FUZZ=ON, clang, ASan + UBSan), one executable per fuzz_*.cpp,
# plus fuzz_make_seeds (generated seed corpora). scripts/fuzz.sh configures build-fuzz/, builds
# the target fuzz_all, replays tests/fuzz/corpus/<harness>/ and the generated seeds, and fuzzes
# each harness for a bounded time. Only the libraries the harnesses need are built.
set(_fuzz_dir ${CMAKE_CURRENT_SOURCE_DIR})
set(_fuzz_link -fsanitize=fuzzer,address,undefined)

# The daemon's message boundary, compiled in directly: tunesim_app would pull in render and DDS.
add_library(tunesim_fuzz_boundary STATIC
  ${CMAKE_SOURCE_DIR}/sim_server/app/message_validation.cpp
  ${CMAKE_SOURCE_DIR}/sim_server/app/frame_request_params.cpp
  ${CMAKE_SOURCE_DIR}/sim_server/render/frame_params.cpp)
target_include_directories(tunesim_fuzz_boundary PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(tunesim_fuzz_boundary PUBLIC tunesim_msgs tunesim_core tunesim_tuning)

# The LCM datagram header parser of the daemon's batched control reader, compiled in directly.
add_library(tunesim_fuzz_lcm_datagram STATIC ${CMAKE_SOURCE_DIR}/sim_server/transport/lcm_datagram.cpp)
target_include_directories(tunesim_fuzz_lcm_datagram PUBLIC ${CMAKE_SOURCE_DIR})

# The daemon's side of the renderer process's socket, compiled in directly: tunesim_render would
# pull in OSMesa and libpng.
add_library(tunesim_fuzz_render_wire STATIC ${CMAKE_SOURCE_DIR}/sim_server/render/render_wire.cpp)
target_include_directories(tunesim_fuzz_render_wire PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(tunesim_fuzz_render_wire PUBLIC tunesim_replay tunesim_core tunesim_physics)

set(_harness_libs
  messages tunesim_msgs
  input_handling tunesim_fuzz_boundary
  request_handling tunesim_fuzz_boundary
  frame_request_handling tunesim_fuzz_boundary
  replay_file tunesim_replay
  tuning_toml tunesim_config
  track_toml tunesim_config
  manoeuvre_toml tunesim_config
  script tunesim_cli_core
  dds_sample_codec tunesim_transport
  lcm_datagram tunesim_fuzz_lcm_datagram
  render_reply tunesim_fuzz_render_wire)
set(TUNESIM_FUZZ_HARNESSES "" CACHE INTERNAL "")
set(_all "")
while(_harness_libs)
  list(POP_FRONT _harness_libs _name _lib)
  add_executable(fuzz_${_name} ${_fuzz_dir}/fuzz_${_name}.cpp)
  target_link_libraries(fuzz_${_name} PRIVATE ${_lib})
  target_link_options(fuzz_${_name} PRIVATE ${_fuzz_link})
  set_target_properties(fuzz_${_name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  list(APPEND _all fuzz_${_name})
endwhile()

add_executable(fuzz_make_seeds ${_fuzz_dir}/make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE tunesim_msgs tunesim_replay tunesim_config)
set_target_properties(fuzz_make_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
add_custom_target(fuzz_all DEPENDS ${_all} fuzz_make_seeds)
