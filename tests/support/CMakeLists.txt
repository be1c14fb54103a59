# What tests and benches share: child processes started from an argv, waits on a condition.
add_library(tunesim_test_support STATIC child_process.cpp)
target_include_directories(tunesim_test_support PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(tunesim_test_support PUBLIC Threads::Threads)
