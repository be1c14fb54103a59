file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(tunesim_core STATIC ${_srcs})
target_include_directories(tunesim_core PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(tunesim_core PUBLIC tunesim_physics tunesim_wire_constants Eigen3::Eigen Threads::Threads)
