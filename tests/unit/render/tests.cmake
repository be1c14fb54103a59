target_link_libraries(${test_target} PRIVATE tunesim_render tunesim_config tunesim_tuning)
