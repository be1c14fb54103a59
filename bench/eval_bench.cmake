target_link_libraries(${bench_target} PRIVATE tunesim_study tunesim_config tunesim_tuning CLI11::CLI11 nlohmann_json::nlohmann_json)
