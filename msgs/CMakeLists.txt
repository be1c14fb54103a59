# Message schemas: lcm-gen turns every msgs/*.lcm into C++ headers (INTERFACE target
# tunesim_msgs, include as <tunesim/state_t.hpp>), a Java jar for lcm-spy
# (msgs/tunesim-types.jar in the build tree, when a JDK is present) and Python bindings
# (msgs/python in the build tree). Generated at build time, never committed.
# Debian's lcm-gen, the one that matches the LCM headers and library we build against: the PyPI
# `lcm` package in build/venv ships a newer lcm-gen (1.5) whose C++ does not compile against
# LCM 1.3's lcm_coretypes.h, and pip builds run with the venv's bin first on PATH.
# (A new cache name, so a build tree configured before this rule finds Debian's one too.)
find_program(TUNESIM_LCM_GEN lcm-gen PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT TUNESIM_LCM_GEN)
  find_program(TUNESIM_LCM_GEN lcm-gen REQUIRED)
endif()
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)

file(GLOB _lcm_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
set(_cpp_dir ${CMAKE_CURRENT_BINARY_DIR}/cpp)
set(_py_dir ${CMAKE_CURRENT_BINARY_DIR}/python)
set(_java_dir ${CMAKE_CURRENT_BINARY_DIR}/java)
# One struct per file, named after the file: state_t.lcm -> tunesim/state_t.hpp.
set(_cpp_headers "")
set(_py_files "")
set(_java_files "")
foreach(f ${_lcm_files})
  get_filename_component(_stem ${f} NAME_WE)
  list(APPEND _cpp_headers ${_cpp_dir}/tunesim/${_stem}.hpp)
  list(APPEND _py_files ${_py_dir}/tunesim/${_stem}.py)
  list(APPEND _java_files ${_java_dir}/tunesim/${_stem}.java)
endforeach()

add_custom_command(OUTPUT ${_cpp_headers}
  COMMAND ${TUNESIM_LCM_GEN} --cpp --cpp-std=c++11 --cpp-hpath ${_cpp_dir} ${_lcm_files}
  DEPENDS ${_lcm_files}
  COMMENT "lcm-gen: C++ message headers")
add_custom_target(tunesim_msgs_cpp ALL DEPENDS ${_cpp_headers})

add_library(tunesim_msgs INTERFACE)
get_filename_component(_repo_root ${CMAKE_CURRENT_SOURCE_DIR} DIRECTORY)
target_include_directories(tunesim_msgs INTERFACE ${_cpp_dir} ${_repo_root})
target_link_libraries(tunesim_msgs INTERFACE PkgConfig::LCM tunesim_wire_constants)
add_dependencies(tunesim_msgs tunesim_msgs_cpp)

add_custom_command(OUTPUT ${_py_files} ${_py_dir}/tunesim/__init__.py
  COMMAND ${TUNESIM_LCM_GEN} --python --ppath ${_py_dir} ${_lcm_files}
  DEPENDS ${_lcm_files}
  COMMENT "lcm-gen: Python message bindings")
add_custom_target(tunesim_msgs_python ALL DEPENDS ${_py_files})

find_package(Java COMPONENTS Development QUIET)
set(LCM_JAR /usr/share/java/lcm.jar CACHE FILEPATH "lcm.jar from liblcm-java")
if(Java_FOUND AND EXISTS ${LCM_JAR})
  set(TUNESIM_TYPES_JAR ${CMAKE_CURRENT_BINARY_DIR}/tunesim-types.jar CACHE INTERNAL "")
  add_custom_command(OUTPUT ${TUNESIM_TYPES_JAR}
    COMMAND ${CMAKE_COMMAND} -E rm -rf ${_java_dir} ${CMAKE_CURRENT_BINARY_DIR}/classes
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_java_dir} ${CMAKE_CURRENT_BINARY_DIR}/classes
    COMMAND ${TUNESIM_LCM_GEN} --java --jpath ${_java_dir} ${_lcm_files}
    COMMAND ${Java_JAVAC_EXECUTABLE} -nowarn -cp ${LCM_JAR} -d ${CMAKE_CURRENT_BINARY_DIR}/classes ${_java_files}
    COMMAND ${Java_JAR_EXECUTABLE} cf ${TUNESIM_TYPES_JAR} -C ${CMAKE_CURRENT_BINARY_DIR}/classes .
    DEPENDS ${_lcm_files}
    COMMENT "lcm-gen + javac: tunesim-types.jar for lcm-spy")
  add_custom_target(tunesim_msgs_java ALL DEPENDS ${TUNESIM_TYPES_JAR})
else()
  message(STATUS "msgs: no JDK or ${LCM_JAR}; tunesim-types.jar is not built")
endif()

# tunesim_msgs_schema: the schemas embedded as text and read at run time (msgs/lcm_schema.hpp):
# the checked path every decode of received bytes takes first, and `tunesim spy`'s decoder.
set(_schema_cpp ${CMAKE_CURRENT_BINARY_DIR}/embedded_lcm_schemas.cpp)
add_custom_command(OUTPUT ${_schema_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUT=${_schema_cpp} -DSCHEMA_DIR=${CMAKE_CURRENT_SOURCE_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_schemas.cmake
  DEPENDS ${_lcm_files} ${CMAKE_CURRENT_SOURCE_DIR}/embed_schemas.cmake
  COMMENT "Embedding msgs/*.lcm for the checked decoder")
add_library(tunesim_msgs_schema STATIC ${_schema_cpp}
  ${CMAKE_CURRENT_SOURCE_DIR}/lcm_schema.cpp ${CMAKE_CURRENT_SOURCE_DIR}/embedded_schema.cpp)
target_include_directories(tunesim_msgs_schema PUBLIC ${_repo_root})
target_link_libraries(tunesim_msgs_schema PUBLIC nlohmann_json::nlohmann_json)
set_target_properties(tunesim_msgs_schema PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(tunesim_msgs INTERFACE tunesim_msgs_schema)

# tunesim-lcm-to-idl: msgs/*.lcm -> the typed DDS topics' IDL and the sample layout table
# (run by sim_server/transport/CMakeLists.txt at build time).
add_executable(tunesim-lcm-to-idl ${CMAKE_CURRENT_SOURCE_DIR}/lcm_to_idl.cpp)
target_link_libraries(tunesim-lcm-to-idl PRIVATE tunesim_msgs_schema)
set(TUNESIM_LCM_FILES ${_lcm_files} CACHE INTERNAL "msgs/*.lcm")
