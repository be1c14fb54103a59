target_link_libraries(${test_target} PRIVATE tunesim_cli tunesim_render tunesim_config tunesim_tuning tunesim_transport tunesim_msgs
  ZLIB::ZLIB Threads::Threads)
if(TARGET tunesim-server)
  add_dependencies(${test_target} tunesim-server)
endif()
