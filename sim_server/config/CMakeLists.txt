file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(tunesim_config STATIC ${_srcs})
target_include_directories(tunesim_config PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(tunesim_config PUBLIC tunesim_physics tunesim_tuning tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
