# include(msgs/wire_constants.cmake) from the root CMakeLists.txt: writes
# <build>/generated/wire/tunesim/wire_constants.hpp with every `const` of msgs/*.lcm as a
# constexpr in namespace tunesim::wire::<struct> (e.g. tunesim::wire::request_t::MODE_MAX), and
# defines the INTERFACE target tunesim_wire_constants. It needs neither lcm-gen nor LCM, so the
# sim path (core) can take its enum values from the schemas in every build, cross builds included.
# lcm-gen's types carry the same constants (tunesim::request_t::MODE_MAX) for code that uses them.
file(GLOB _wire_lcm_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_LIST_DIR}/*.lcm)
list(SORT _wire_lcm_files)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_wire_lcm_files})
set(_wire_body "")
set(_wire_table "")
foreach(f ${_wire_lcm_files})
  file(READ ${f} _text)
  # Semicolons separate CMake list items: mark them before matching, drop comments.
  string(REPLACE ";" "@SEMI@" _text "${_text}")
  string(REGEX REPLACE "//[^\n]*" "" _text "${_text}")
  string(REGEX MATCH "struct[ \t\r\n]+([A-Za-z0-9_]+)" _m "${_text}")
  set(_struct ${CMAKE_MATCH_1})
  string(REGEX MATCHALL "const[ \t\r\n]+[a-z0-9_]+[ \t\r\n]+[^@]+@SEMI@" _decls "${_text}")
  if(NOT _decls)
    continue()
  endif()
  string(APPEND _wire_body "struct ${_struct} {\n")
  foreach(d ${_decls})
    string(REGEX REPLACE "@SEMI@$" "" d "${d}")
    string(REGEX REPLACE "[ \t\r\n]+" " " d "${d}")
    string(REGEX MATCH "^const ([a-z0-9_]+) (.*)$" _m "${d}")
    set(_type ${CMAKE_MATCH_1})
    set(_rest ${CMAKE_MATCH_2})
    if(_type STREQUAL "byte")
      set(_type uint8_t)
    endif()
    string(REPLACE "," ";" _items "${_rest}")
    foreach(item ${_items})
      string(STRIP "${item}" item)
      string(REGEX REPLACE " *= *" " = " item "${item}")
      string(APPEND _wire_body "  static constexpr ${_type} ${item};\n")
      string(REGEX MATCH "^([A-Za-z0-9_]+) = (.*)$" _m "${item}")
      string(APPEND _wire_table "    {\"${_struct}\", \"${CMAKE_MATCH_1}\", ${_struct}::${CMAKE_MATCH_1}},\n")
    endforeach()
  endforeach()
  string(APPEND _wire_body "};\n")
endforeach()
set(_wire_dir ${CMAKE_BINARY_DIR}/generated/wire)
file(CONFIGURE OUTPUT ${_wire_dir}/tunesim/wire_constants.hpp CONTENT
  "#pragma once\n// Generated from msgs/*.lcm by msgs/wire_constants.cmake; do not edit.\n#include <cstdint>\n\nnamespace tunesim::wire {\n\n${_wire_body}
// Every constant above by name, for tests that compare the schemas with their comments.
struct Constant {
  const char* type;
  const char* name;
  double value;
};
inline constexpr Constant kConstants[] = {
${_wire_table}};

}  // namespace tunesim::wire\n")
add_library(tunesim_wire_constants INTERFACE)
target_include_directories(tunesim_wire_constants INTERFACE ${_wire_dir} ${CMAKE_CURRENT_LIST_DIR}/..)
