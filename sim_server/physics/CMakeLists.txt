file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(tunesim_physics STATIC ${_srcs})
target_include_directories(tunesim_physics PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(tunesim_physics PUBLIC Eigen3::Eigen tunesim_sleef)
