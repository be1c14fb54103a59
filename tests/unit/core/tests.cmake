target_link_libraries(${test_target} PRIVATE tunesim_core tunesim_tuning)
