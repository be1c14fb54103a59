# Runs the real tunesim-replay, tunesim and tunesim-server binaries; reads their MCAP files with
# the vendored C++ reader and with the Python `mcap` package of the project's venv (read_mcap.py).
target_link_libraries(${test_target} PRIVATE tunesim_replay tunesim_config tunesim_tuning tunesim_driver
  tunesim_mcap tunesim_transport tunesim_msgs nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(${test_target} PRIVATE
  TUNESIM_VENV_PYTHON="${CMAKE_BINARY_DIR}/venv/bin/python"
  TUNESIM_READ_MCAP_PY="${CMAKE_CURRENT_LIST_DIR}/read_mcap.py"
  TUNESIM_FOXGLOVE_JSONSCHEMA="${CMAKE_CURRENT_LIST_DIR}/foxglove/node_modules/.foxglove-jsonschema.json")
foreach(_dep tunesim-replay tunesim tunesim-server)
  if(TARGET ${_dep})
    add_dependencies(${test_target} ${_dep})
  endif()
endforeach()
target_link_libraries(${test_target} PRIVATE tunesim_cli)  # server_harness.hpp: TestClient wraps the CLI's Client
