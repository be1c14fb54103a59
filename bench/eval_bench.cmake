target_link_libraries(${bench_target} PRIVATE tunesim_study tunesim_config tunesim_tuning CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(${bench_target} PRIVATE TUNESIM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
