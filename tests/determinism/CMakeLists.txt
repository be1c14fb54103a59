# Determinism checks: the libm symbol scan of the sim-path libraries.
if(TUNESIM_TESTS AND NOT TUNESIM_PROBE_ONLY)
  # The scan is only meaningful when the sim path uses SLEEF (TUNESIM_LIBM_MATH=OFF).
  if(NOT TUNESIM_LIBM_MATH)
    set(_sim_libs tunesim_core tunesim_physics tunesim_tuning tunesim_config tunesim_driver tunesim_replay)
    set(_files)
    foreach(_lib ${_sim_libs})
      list(APPEND _files $<TARGET_FILE:${_lib}>)
    endforeach()
    add_test(NAME determinism.libm_symbols
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/libm_symbol_scan.sh ${_files})
    # The scan must see a libm call when there is one: an object that calls std::sin and std::atan2.
    add_library(tunesim_libm_canary OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/libm_canary.cpp)
    add_test(NAME determinism.libm_symbols_detects_a_call
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/libm_symbol_scan.sh $<TARGET_OBJECTS:tunesim_libm_canary>)
    set_tests_properties(determinism.libm_symbols_detects_a_call PROPERTIES
      PASS_REGULAR_EXPRESSION "libm_canary[^ ]*o references libm's 'atan2'.*libm_canary[^ ]*o references libm's 'sin'")
  endif()
endif()
