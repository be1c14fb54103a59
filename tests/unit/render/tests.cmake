target_link_libraries(${test_target} PRIVATE tunesim_render tunesim_config tunesim_tuning)
# RenderProcess tests start the real renderer program.
add_dependencies(${test_target} tunesim-renderer)
