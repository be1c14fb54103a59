# Manoeuvres run in-process (runner, metrics, reports) and build/bin/tunesim-eval.
file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(tunesim_study STATIC ${_srcs})
target_include_directories(tunesim_study PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(tunesim_study PUBLIC tunesim_core tunesim_driver tunesim_physics nlohmann_json::nlohmann_json)

add_executable(tunesim-eval tool/tunesim_eval.cpp tool/telemetry_plot.cpp)
target_link_libraries(tunesim-eval PRIVATE tunesim_study tunesim_config tunesim_tuning tunesim_plot CLI11::CLI11 nlohmann_json::nlohmann_json)
