# Determinism checks: the probe (golden drive, recording verify), the golden pin, the libm symbol
# scan of the sim-path libraries and the cross-build check (cross_check.sh, run by ./test.sh).
add_executable(tunesim-determinism-probe ${CMAKE_CURRENT_SOURCE_DIR}/determinism_probe.cpp)
target_link_libraries(tunesim-determinism-probe PRIVATE tunesim_replay tunesim_config tunesim_tuning tunesim_driver CLI11::CLI11)
target_compile_definitions(tunesim-determinism-probe PRIVATE TUNESIM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

if(TUNESIM_TESTS AND NOT TUNESIM_PROBE_ONLY)
  add_test(NAME determinism.golden
    COMMAND tunesim-determinism-probe check ${CMAKE_SOURCE_DIR}/tests/golden/gym_drive.golden)
  # The scan is only meaningful when the sim path uses SLEEF (TUNESIM_LIBM_MATH=OFF).
  if(NOT TUNESIM_LIBM_MATH)
    set(_sim_libs tunesim_core tunesim_physics tunesim_tuning tunesim_config tunesim_driver tunesim_replay)
    if(TARGET tunesim_study)
      list(APPEND _sim_libs tunesim_study)  # manoeuvre runs and their metrics
    endif()
    set(_files)
    foreach(_lib ${_sim_libs})
      list(APPEND _files $<TARGET_FILE:${_lib}>)
    endforeach()
    add_test(NAME determinism.libm_symbols
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/libm_symbol_scan.sh ${_files} $<TARGET_OBJECTS:tunesim-determinism-probe>)
    # The scan must see a libm call when there is one: an object that calls std::sin and std::atan2.
    add_library(tunesim_libm_canary OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/libm_canary.cpp)
    add_test(NAME determinism.libm_symbols_detects_a_call
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/libm_symbol_scan.sh $<TARGET_OBJECTS:tunesim_libm_canary>)
    set_tests_properties(determinism.libm_symbols_detects_a_call PROPERTIES
      PASS_REGULAR_EXPRESSION "libm_canary[^ ]*o references libm's 'atan2'.*libm_canary[^ ]*o references libm's 'sin'")
  endif()
endif()
