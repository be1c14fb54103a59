target_link_libraries(${test_target} PRIVATE tunesim_transport tunesim_msgs nlohmann_json::nlohmann_json ZLIB::ZLIB Threads::Threads)
# The data-directory and journal tests craft and read replay files with the replay file API.
if(TARGET tunesim_replay)
  target_link_libraries(${test_target} PRIVATE tunesim_replay)
endif()
foreach(_dep tunesim-server tunesim-replay)
  if(TARGET ${_dep})
    add_dependencies(${test_target} ${_dep})
  endif()
endforeach()
target_link_libraries(${test_target} PRIVATE tunesim_cli)  # server_harness.hpp: TestClient wraps the CLI's Client
