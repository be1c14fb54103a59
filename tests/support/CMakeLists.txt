# What tests and benches share: child processes started from an argv, waits on a condition.
add_library(tunesim_test_support STATIC child_process.cpp)
target_include_directories(tunesim_test_support PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(tunesim_test_support PUBLIC Threads::Threads)
# A publisher flooding INPUT from a process of its own (overload tests, tunesim-server-bench).
add_executable(tunesim-test-flooder flooder_main.cpp)
target_link_libraries(tunesim-test-flooder PRIVATE tunesim_transport tunesim_msgs)
set_target_properties(tunesim-test-flooder PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
