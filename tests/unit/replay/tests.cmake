target_link_libraries(${test_target} PRIVATE tunesim_replay tunesim_config tunesim_tuning tunesim_driver)
# The cross-process tests run the real tunesim-replay binary.
add_dependencies(${test_target} tunesim-replay)
