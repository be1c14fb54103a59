target_link_libraries(${test_target} PRIVATE tunesim_transport tunesim_msgs Threads::Threads)
find_package(OpenSSL REQUIRED)  # auth_test checks the HMAC primitive directly
target_link_libraries(${test_target} PRIVATE OpenSSL::Crypto)
# dds_sample_codec_test builds C samples of the idlc-generated types (tunesim_types.h).
find_package(CycloneDDS REQUIRED)
target_link_libraries(${test_target} PRIVATE CycloneDDS::ddsc)
target_include_directories(${test_target} PRIVATE ${CMAKE_BINARY_DIR}/sim_server/transport)
add_dependencies(${test_target} tunesim_dds_types_generate tunesim-lcm-to-idl)
target_compile_definitions(${test_target} PRIVATE TUNESIM_LCM_TO_IDL="$<TARGET_FILE:tunesim-lcm-to-idl>")
