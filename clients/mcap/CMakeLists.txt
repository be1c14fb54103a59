# tunesim_mcap: MCAP logs of tunesim messages as JSON with a JSON Schema per channel (what
# Foxglove and PlotJuggler read), for `tunesim record` and `tunesim-replay export`.
add_library(tunesim_mcap STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/mcap_impl.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/lcm_json_schema.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/mcap_log.cpp)
target_include_directories(tunesim_mcap PUBLIC ${CMAKE_SOURCE_DIR})
find_package(OpenSSL REQUIRED)  # EVP_EncodeBlock: base64 of image bytes
target_link_libraries(tunesim_mcap PUBLIC mcap_headers tunesim_msgs_schema nlohmann_json::nlohmann_json
  PRIVATE OpenSSL::Crypto)
