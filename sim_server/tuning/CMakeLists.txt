# tunesim_tuning: designer parameters -> physics parameters, validation, stability report.
# Depends only on the standard library, Eigen, the header sim_server/physics/car_params.hpp and the
# clamp rule it shares with the physics (sim_server/physics/clamp_limits.hpp, in tunesim_physics).
file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(tunesim_tuning STATIC ${_srcs})
target_include_directories(tunesim_tuning PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(tunesim_tuning PUBLIC tunesim_physics Eigen3::Eigen)

# tunesim-tune: solve a tuning file and print derived parameters and the stability report.
# It drives the standard lap in-process (sim_server/demo/lap_run) to count how often limits bind.
# --plot draws the stability region and the step response with gnuplot (tool/tuning_plot.*).
add_library(tunesim_tuning_plot STATIC ${CMAKE_CURRENT_SOURCE_DIR}/tool/tuning_plot.cpp)
target_link_libraries(tunesim_tuning_plot PUBLIC tunesim_tuning tunesim_plot)
add_executable(tunesim-tune ${CMAKE_CURRENT_SOURCE_DIR}/tool/tunesim_tune.cpp ${CMAKE_SOURCE_DIR}/sim_server/demo/lap_run.cpp)
target_link_libraries(tunesim-tune PRIVATE tunesim_config tunesim_tuning tunesim_tuning_plot tunesim_core tunesim_driver
                      CLI11::CLI11 nlohmann_json::nlohmann_json)
