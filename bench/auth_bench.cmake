find_package(benchmark REQUIRED)
target_link_libraries(${bench_target} PRIVATE tunesim_transport tunesim_msgs benchmark::benchmark)
