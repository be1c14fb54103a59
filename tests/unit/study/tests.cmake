# lap_manoeuvre_test compares the lap manoeuvre with tunesim-demo's lap (sim_server/demo/lap_run.cpp).
target_sources(${test_target} PRIVATE ${CMAKE_SOURCE_DIR}/sim_server/demo/lap_run.cpp)
target_link_libraries(${test_target} PRIVATE tunesim_study tunesim_config tunesim_tuning tunesim_driver nlohmann_json::nlohmann_json)
# eval_tool_test runs the real tunesim-eval binary.
add_dependencies(${test_target} tunesim-eval)
