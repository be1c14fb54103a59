find_package(benchmark REQUIRED)
find_package(CycloneDDS REQUIRED)
target_link_libraries(${bench_target} PRIVATE tunesim_transport tunesim_msgs benchmark::benchmark CycloneDDS::ddsc)
