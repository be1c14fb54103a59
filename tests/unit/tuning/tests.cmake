target_link_libraries(${test_target} PRIVATE tunesim_tuning tunesim_config nlohmann_json::nlohmann_json)
# tool_test.cpp runs the real tunesim-tune binary.
add_dependencies(${test_target} tunesim-tune)
# tuning_plot_test builds the --plot job (tool/tuning_plot) and decodes the tool's PNG.
target_link_libraries(${test_target} PRIVATE tunesim_tuning_plot tunesim_render)
