target_link_libraries(${bench_target} PRIVATE tunesim_test_support tunesim_transport tunesim_msgs CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
if(TARGET tunesim-server)
  add_dependencies(${bench_target} tunesim-server)
  add_dependencies(${bench_target} tunesim-test-flooder)  # the flood bench's publishers
endif()
