target_link_libraries(${test_target} PRIVATE tunesim_transport tunesim_msgs nlohmann_json::nlohmann_json ZLIB::ZLIB Threads::Threads)
if(TARGET tunesim-server)
  add_dependencies(${test_target} tunesim-server)
endif()
if(TARGET tunesim)  # server_auth_test runs the CLI against forged and real servers
  add_dependencies(${test_target} tunesim)
endif()
if(TARGET tunesim-eval)  # server_manoeuvre_test compares RUN_MANOEUVRE with the offline tool
  add_dependencies(${test_target} tunesim-eval)
endif()
target_link_libraries(${test_target} PRIVATE tunesim_cli)  # server_harness.hpp: TestClient wraps the CLI's Client
add_dependencies(${test_target} tunesim-test-flooder)  # server_overload_test: a flooder process
