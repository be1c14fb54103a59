# One executable per bench/*.cpp: bench/foo_bar.cpp -> build/bin/tunesim-foo-bar, or
# bench/tunesim_bench.cpp -> tunesim-bench. bench/<stem>.cmake lists what it links:
#   target_link_libraries(${bench_target} PRIVATE ...)
# Benchmarks print figures (and --json); they never assert timings.
file(GLOB _bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${_bench_srcs})
  get_filename_component(_stem ${src} NAME_WE)
  string(REPLACE "_" "-" _name ${_stem})
  string(REGEX REPLACE "^tunesim-" "" _name ${_name})
  set(bench_target tunesim-${_name})
  add_executable(${bench_target} ${src})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${_stem}.cmake)
    include(${CMAKE_CURRENT_SOURCE_DIR}/${_stem}.cmake)
  endif()
endforeach()
