target_link_libraries(${test_target} PRIVATE tunesim_transport tunesim_msgs Threads::Threads)
