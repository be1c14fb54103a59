cmake_minimum_required(VERSION 3.22)
project(tunesim VERSION 0.1.0 LANGUAGES C CXX)

option(TUNESIM_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(TUNESIM_TSAN "Build with the thread sanitizer (scripts/sanitize.sh tsan)" OFF)
option(TUNESIM_FUZZ "Build only the libFuzzer harnesses of tests/fuzz and what they need (clang; scripts/fuzz.sh)" OFF)
option(TUNESIM_BENCH "Build the benchmark programs in bench/" ON)
option(TUNESIM_TESTS "Build the tests in tests/" ON)
option(TUNESIM_LIBM_MATH "CPU-dependent math as before: libm's sin/cos/atan2/... and Eigen's SIMD (only to measure the cost of determinism)" OFF)
option(TUNESIM_PROBE_ONLY "Build only the determinism probe and the sim-path libraries it needs (cross builds)" OFF)
option(TUNESIM_PYTHON "Build the Python extension tunesim._core (clients/python; pip sets this)" OFF)
option(TUNESIM_PYTHON_ONLY "Build only the sim-path libraries and the Python extension (what pip install ./clients/python builds)" OFF)
if(TUNESIM_PYTHON_ONLY)
  set(TUNESIM_PYTHON ON)
  set(TUNESIM_TESTS OFF)
  set(TUNESIM_BENCH OFF)
endif()
if(TUNESIM_PYTHON)
  # The static sim-path libraries are linked into a shared module.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

# Determinism: no fused multiply-add contraction, no fast-math, same flags everywhere.
set(TUNESIM_FP_FLAGS -ffp-contract=off -fno-fast-math)
add_compile_options(${TUNESIM_FP_FLAGS} -Wall -Wextra -Wno-unused-parameter)
# Eigen's explicit SIMD sums reductions (dot, norm, matrix products) in an order that depends on
# the vector width (SSE2, AVX, NEON), so -march=native and aarch64 builds would round differently.
# Scalar Eigen evaluates every expression in one order everywhere. Defined for every target: an
# inline Eigen function compiled both ways in one program would break the one-definition rule.
if(NOT TUNESIM_LIBM_MATH)
  add_compile_definitions(EIGEN_DONT_VECTORIZE)
endif()
if(TUNESIM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(TUNESIM_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(TUNESIM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TUNESIM_FUZZ needs clang (CXX=clang++-14); see scripts/fuzz.sh")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g
                      -fsanitize-coverage-ignorelist=${CMAKE_SOURCE_DIR}/tests/fuzz/coverage_ignorelist.txt
                      -fsanitize-ignorelist=${CMAKE_SOURCE_DIR}/tests/fuzz/ubsan_ignorelist.txt)
  add_link_options(-fsanitize=address,undefined)
  set(TUNESIM_TESTS OFF)
  set(TUNESIM_BENCH OFF)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)  # crc32 of replay chunks, snapshots and frames; compression

# Deterministic transcendental functions for the sim path (sim_server/core/det_math.hpp).
find_path(SLEEF_INCLUDE_DIR sleef.h REQUIRED)
find_library(SLEEF_LIBRARY sleef REQUIRED)
add_library(tunesim_sleef INTERFACE)
if(TUNESIM_LIBM_MATH)
  target_compile_definitions(tunesim_sleef INTERFACE TUNESIM_LIBM_MATH)
  set(TUNESIM_MATH_SOURCE "libm+eigen-simd")
else()
  target_include_directories(tunesim_sleef SYSTEM INTERFACE ${SLEEF_INCLUDE_DIR})
  target_link_libraries(tunesim_sleef INTERFACE ${SLEEF_LIBRARY})
  set(TUNESIM_MATH_SOURCE "sleef-cinz-purec-u35+eigen-scalar")
endif()

# Build fingerprint recorded in replay files: compiler, version, flags, source revision.
execute_process(COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE TUNESIM_GIT_REVISION
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT TUNESIM_GIT_REVISION)
  set(TUNESIM_GIT_REVISION "unknown")
endif()
string(TOUPPER "${CMAKE_BUILD_TYPE}" _bt)
set(TUNESIM_BUILD_FINGERPRINT
  "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}; ${CMAKE_BUILD_TYPE} ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${_bt}} ${TUNESIM_FP_FLAGS}; rev ${TUNESIM_GIT_REVISION}; arch ${CMAKE_SYSTEM_PROCESSOR}; math ${TUNESIM_MATH_SOURCE}")

# The schemas' constants as one dependency-free header (tunesim/wire_constants.hpp), for every build.
include(msgs/wire_constants.cmake)

# Every module directory owns its CMakeLists.txt; sources are globbed so a new file needs no edit here.
foreach(dir
    msgs third_party/mcap clients/mcap
    sim_server/core sim_server/physics sim_server/plot sim_server/tuning sim_server/config sim_server/driver
    sim_server/replay sim_server/render sim_server/transport sim_server/app sim_server/demo sim_server/study
    clients/cli tests/support bench)
  if(dir STREQUAL "bench" AND NOT TUNESIM_BENCH)
    continue()
  endif()
  if(TUNESIM_FUZZ AND NOT dir MATCHES "^(msgs|sim_server/(core|physics|tuning|config|replay|transport)|clients/cli)$")
    continue()
  endif()
  if(TUNESIM_PROBE_ONLY AND NOT dir MATCHES "^sim_server/(core|physics|tuning|config|driver|replay)$")
    continue()
  endif()
  if(TUNESIM_PYTHON_ONLY AND NOT dir MATCHES "^(msgs|sim_server/(core|physics|plot|tuning|config|driver|replay|study))$")
    continue()
  endif()
  add_subdirectory(${dir})
endforeach()

if(TUNESIM_PYTHON)
  add_subdirectory(clients/python)
endif()

if(TUNESIM_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(TUNESIM_PROBE_ONLY)
  set(TUNESIM_TESTS OFF)
  add_subdirectory(tests/determinism)
endif()

# cmake --install build --prefix P: the programs in P/bin, the shipped data/ in P/share/tunesim/data,
# where an installed program finds its defaults (sim_server/config/data_path.hpp: <bin>/../share/tunesim/data).
set(TUNESIM_INSTALLED_PROGRAMS "")
foreach(_program tunesim-server tunesim-renderer tunesim tunesim-tune tunesim-eval tunesim-replay tunesim-demo)
  if(TARGET ${_program})
    list(APPEND TUNESIM_INSTALLED_PROGRAMS ${_program})
  endif()
endforeach()
if(TUNESIM_BENCH AND TARGET tunesim-bench)
  get_property(_bench_targets DIRECTORY bench PROPERTY BUILDSYSTEM_TARGETS)
  list(APPEND TUNESIM_INSTALLED_PROGRAMS ${_bench_targets})
endif()
if(TUNESIM_INSTALLED_PROGRAMS)
  install(TARGETS ${TUNESIM_INSTALLED_PROGRAMS} RUNTIME DESTINATION bin COMPONENT programs)
  install(DIRECTORY ${CMAKE_SOURCE_DIR}/data/ DESTINATION share/tunesim/data COMPONENT programs)
  if(TUNESIM_TYPES_JAR AND TARGET tunesim_msgs_java)  # `tunesim lcm-spy` finds it at <bin>/../share/tunesim/java
    install(FILES ${TUNESIM_TYPES_JAR} DESTINATION share/tunesim/java COMPONENT programs OPTIONAL)
  endif()
endif()

if(TUNESIM_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
