# The lcm-gen Python message types for the tunesim wheel, as the subpackage tunesim._lcm.
#
# lcm-gen names the Python package after the schemas' package, `tunesim`, which is this
# package's own name; --package-prefix tunesim._lcm makes it tunesim._lcm.tunesim (the
# generated modules import each other by that name), so the types sit inside the wheel
# without shadowing it. clients/python/src/tunesim/_messages.py imports them from there.
#
# Use from the package's CMakeLists.txt with one line, after the extension target _core:
#   include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/lcm_types.cmake)
# It adds the target tunesim_lcm_python_types (built by default, and before _core, so a wheel
# build limited to build.targets = ["_core", ...] makes it too) and installs tunesim/_lcm/ into
# ${TUNESIM_LCM_TYPES_INSTALL_DIR} (default "tunesim", the package directory in the wheel) as
# install component ${TUNESIM_LCM_TYPES_COMPONENT} (default "python", the wheel's).
# TUNESIM_LCM_GEN: msgs/CMakeLists.txt's lcm-gen (Debian's, not the PyPI package's in the venv).
if(NOT TUNESIM_LCM_GEN)
  message(FATAL_ERROR "lcm_types.cmake: include it after add_subdirectory(msgs)")
endif()
get_filename_component(_tunesim_msgs_dir ${CMAKE_CURRENT_LIST_DIR}/../../../msgs ABSOLUTE)
if(NOT DEFINED TUNESIM_LCM_TYPES_INSTALL_DIR)
  set(TUNESIM_LCM_TYPES_INSTALL_DIR tunesim)
endif()
if(NOT DEFINED TUNESIM_LCM_TYPES_COMPONENT)
  set(TUNESIM_LCM_TYPES_COMPONENT python)
endif()

file(GLOB _tunesim_lcm_schemas CONFIGURE_DEPENDS ${_tunesim_msgs_dir}/*.lcm)
if(NOT _tunesim_lcm_schemas)
  message(FATAL_ERROR "lcm_types.cmake: no *.lcm schemas in ${_tunesim_msgs_dir}")
endif()
set(_tunesim_lcm_out ${CMAKE_CURRENT_BINARY_DIR}/lcm_python)
set(_tunesim_lcm_pkg ${_tunesim_lcm_out}/tunesim/_lcm)
set(_tunesim_lcm_outputs ${_tunesim_lcm_pkg}/__init__.py ${_tunesim_lcm_pkg}/tunesim/__init__.py)
foreach(_schema ${_tunesim_lcm_schemas})
  get_filename_component(_stem ${_schema} NAME_WE)  # one struct per file, named after it
  list(APPEND _tunesim_lcm_outputs ${_tunesim_lcm_pkg}/tunesim/${_stem}.py)
endforeach()

add_custom_command(OUTPUT ${_tunesim_lcm_outputs}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${_tunesim_lcm_out}  # no module of a removed schema stays
  COMMAND ${TUNESIM_LCM_GEN} --python --package-prefix tunesim._lcm --ppath ${_tunesim_lcm_out}
          ${_tunesim_lcm_schemas}
  DEPENDS ${_tunesim_lcm_schemas}
  COMMENT "lcm-gen: Python message types as tunesim._lcm")
add_custom_target(tunesim_lcm_python_types ALL DEPENDS ${_tunesim_lcm_outputs})
if(TARGET _core)
  add_dependencies(_core tunesim_lcm_python_types)
endif()

# Only _lcm/: lcm-gen also writes an empty tunesim/__init__.py, which must not replace the package's.
install(DIRECTORY ${_tunesim_lcm_pkg} DESTINATION ${TUNESIM_LCM_TYPES_INSTALL_DIR}
        COMPONENT ${TUNESIM_LCM_TYPES_COMPONENT} FILES_MATCHING PATTERN "*.py")
