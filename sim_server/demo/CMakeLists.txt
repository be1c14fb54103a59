add_executable(tunesim-demo demo_main.cpp lap_run.cpp)
target_link_libraries(tunesim-demo PRIVATE tunesim_core tunesim_driver tunesim_config tunesim_tuning CLI11::CLI11 nlohmann_json::nlohmann_json)
