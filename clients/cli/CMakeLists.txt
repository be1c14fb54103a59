# The `tunesim` command-line client. tunesim_cli_core (script format, request/input parsing,
# run-time LCM schema decoding, spy and lap statistics) needs no transport and is unit tested;
# tunesim_cli adds the connection and the subcommands; main.cpp is the executable.
# The run-time schema decoder (lcm_schema.hpp) is msgs/'s tunesim_msgs_schema.
set(_core_names request_spec input_spec script_format lap_summary spy_stats)
set(_core_srcs "")
foreach(n ${_core_names})
  list(APPEND _core_srcs ${CMAKE_CURRENT_SOURCE_DIR}/${n}.cpp)
endforeach()
add_library(tunesim_cli_core STATIC ${_core_srcs})
target_include_directories(tunesim_cli_core PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(tunesim_cli_core PUBLIC tunesim_msgs_schema nlohmann_json::nlohmann_json)

if(NOT TARGET tunesim_msgs OR NOT TARGET tunesim_transport)
  message(STATUS "clients/cli: msgs or transport missing; the tunesim executable is not built")
  return()
endif()

file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM _srcs ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
foreach(n ${_core_names})
  list(REMOVE_ITEM _srcs ${CMAKE_CURRENT_SOURCE_DIR}/${n}.cpp)
endforeach()
add_library(tunesim_cli STATIC ${_srcs})
target_link_libraries(tunesim_cli PUBLIC tunesim_cli_core tunesim_msgs tunesim_transport CLI11::CLI11 Threads::Threads)
if(TARGET tunesim_mcap)  # `tunesim record` (cmd_record.cpp)
  target_link_libraries(tunesim_cli PUBLIC tunesim_mcap)
else()
  message(FATAL_ERROR "clients/cli: tunesim_mcap (clients/mcap) is missing; `tunesim record` needs it")
endif()
# The closed-loop driver (script `drive` steps) needs the path follower and the track loader.
if(TARGET tunesim_driver AND TARGET tunesim_config AND TARGET tunesim_tuning)
  target_link_libraries(tunesim_cli PUBLIC tunesim_driver tunesim_config)
  target_compile_definitions(tunesim_cli PUBLIC TUNESIM_CLI_HAS_DRIVER=1)
endif()
target_compile_definitions(tunesim_cli PRIVATE TUNESIM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
if(TUNESIM_TYPES_JAR)
  target_compile_definitions(tunesim_cli PRIVATE TUNESIM_TYPES_JAR="${TUNESIM_TYPES_JAR}")
endif()

add_executable(tunesim ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(tunesim PRIVATE tunesim_cli)
