# Runs the real tunesim-server and tunesim binaries as child processes; links nothing of them.
target_link_libraries(${test_target} PRIVATE nlohmann_json::nlohmann_json tunesim_cli_core tunesim_transport)  # transport: the test key
foreach(_dep tunesim tunesim-server)
  if(TARGET ${_dep})
    add_dependencies(${test_target} ${_dep})
  endif()
endforeach()
