target_link_libraries(${test_target} PRIVATE tunesim_cli_core)
