target_link_libraries(${test_target} PRIVATE tunesim_cli_core)
target_link_libraries(${test_target} PRIVATE tunesim_cli)  # client_ack_test: the Client over memq://
