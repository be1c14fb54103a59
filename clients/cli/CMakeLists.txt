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
target_link_libraries(tunesim_cli_core PUBLIC tunesim_msgs nlohmann_json::nlohmann_json)

if(TUNESIM_FUZZ)
  return()  # the fuzz build needs only tunesim_cli_core (the script harness)
endif()

file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM _srcs ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
foreach(n ${_core_names})
  list(REMOVE_ITEM _srcs ${CMAKE_CURRENT_SOURCE_DIR}/${n}.cpp)
endforeach()
add_library(tunesim_cli STATIC ${_srcs})
# The closed-loop driver (script `drive` steps) needs the path follower and the track loader.
target_link_libraries(tunesim_cli PUBLIC tunesim_cli_core tunesim_msgs tunesim_transport tunesim_driver tunesim_config
  tunesim_mcap CLI11::CLI11 Threads::Threads ZLIB::ZLIB)  # tunesim_mcap: `tunesim record`
if(TUNESIM_TYPES_JAR)
  target_compile_definitions(tunesim_cli PRIVATE TUNESIM_TYPES_JAR="${TUNESIM_TYPES_JAR}")
endif()

add_executable(tunesim ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(tunesim PRIVATE tunesim_cli)
