# Runs the offline programs as child processes from other directories; links nothing of them.
target_link_libraries(${test_target} PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(${test_target} tunesim-demo tunesim-eval)
if(TARGET tunesim-bench)
  add_dependencies(${test_target} tunesim-bench)
  target_compile_definitions(${test_target} PRIVATE TUNESIM_TEST_HAVE_BENCH=1)
endif()
# install_test.cpp: `cmake --install` of this build into a temp prefix (every installed program built).
target_compile_definitions(${test_target} PRIVATE TUNESIM_CMAKE_COMMAND="${CMAKE_COMMAND}" TUNESIM_BUILD_DIR="${CMAKE_BINARY_DIR}")
target_link_libraries(${test_target} PRIVATE tunesim_transport)  # the test key (tests/support/test_key.hpp)
if(TUNESIM_INSTALLED_PROGRAMS)
  add_dependencies(${test_target} ${TUNESIM_INSTALLED_PROGRAMS})
endif()
if(TARGET tunesim_msgs_java)  # install_test runs the installed `tunesim lcm-spy --print-command`
  add_dependencies(${test_target} tunesim_msgs_java)
  target_compile_definitions(${test_target} PRIVATE TUNESIM_TEST_HAVE_TYPES_JAR=1)
endif()
