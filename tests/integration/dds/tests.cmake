# typed_dds_test: the daemon seen by a plain Cyclone participant with the idlc C types.
find_package(CycloneDDS REQUIRED)
target_link_libraries(${test_target} PRIVATE tunesim_transport tunesim_msgs CycloneDDS::ddsc Threads::Threads)
target_include_directories(${test_target} PRIVATE ${CMAKE_BINARY_DIR}/sim_server/transport)
add_dependencies(${test_target} tunesim_dds_types_generate)
if(TARGET tunesim-server)
  add_dependencies(${test_target} tunesim-server)
endif()

# A plain Cyclone DDS Python subscriber (PyPI cyclonedds, types from `idlc -l py` on the generated
# IDL) reads STATE from the daemon with only data/dds/cyclonedds-loopback.xml. Needs the venv
# (scripts/python_env.sh) and the Python types (scripts/dds_python_types.sh); ./test.sh makes
# both. Skipped (exit 77) when they are missing, e.g. in a build without Python set up.
add_test(NAME dds_python_subscriber
  COMMAND ${CMAKE_CURRENT_LIST_DIR}/python_subscriber_test.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(dds_python_subscriber PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)

# A DDS participant in a second process with a foreign type (XTypes kinds Cyclone 0.10 lacks) on
# the daemon's topics: the daemon survives it and keeps ticking and serving a DDS client
# (sim_server/transport/dds_type_guard.h). Needs the venv; skipped (77) without it.
add_test(NAME dds_hostile_type
  COMMAND ${CMAKE_CURRENT_LIST_DIR}/hostile_type_test.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(dds_hostile_type PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180)
target_link_libraries(${test_target} PRIVATE tunesim_cli)  # server_harness.hpp: TestClient wraps the CLI's Client
