target_link_libraries(${test_target} PRIVATE tunesim_transport tunesim_msgs Threads::Threads)
find_package(OpenSSL REQUIRED)  # auth_test checks the HMAC primitive directly
target_link_libraries(${test_target} PRIVATE OpenSSL::Crypto)
