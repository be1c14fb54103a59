# Result<T> is header-only; message_validation (tunesim_app) shows a boundary's errors.
target_link_libraries(${test_target} PRIVATE tunesim_app)
