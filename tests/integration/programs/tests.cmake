# Runs the offline programs as child processes from other directories; links nothing of them.
target_link_libraries(${test_target} PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(${test_target} tunesim-demo tunesim-eval)
if(TARGET tunesim-bench)
  add_dependencies(${test_target} tunesim-bench)
  target_compile_definitions(${test_target} PRIVATE TUNESIM_TEST_HAVE_BENCH=1)
endif()
