target_link_libraries(${bench_target} PRIVATE tunesim_render tunesim_config CLI11::CLI11 Threads::Threads)
target_compile_definitions(${bench_target} PRIVATE TUNESIM_BIN_DIR_FOR_BENCH="${CMAKE_BINARY_DIR}/bin"
  TUNESIM_SOURCE_DIR_FOR_BENCH="${CMAKE_SOURCE_DIR}")
add_dependencies(${bench_target} tunesim-renderer)
