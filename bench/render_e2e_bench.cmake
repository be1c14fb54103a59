target_link_libraries(${bench_target} PRIVATE tunesim_test_support tunesim_render tunesim_transport tunesim_msgs ZLIB::ZLIB Threads::Threads
  CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(${bench_target} PRIVATE TUNESIM_BIN_DIR_FOR_BENCH="${CMAKE_BINARY_DIR}/bin")
