file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(tunesim_driver STATIC ${_srcs})
target_include_directories(tunesim_driver PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(tunesim_driver PUBLIC tunesim_physics)
