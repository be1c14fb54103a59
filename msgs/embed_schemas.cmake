# cmake -P embed_schemas.cmake -DOUT=<file.cpp> -DSCHEMA_DIR=<msgs dir>
# Writes a C++ source that returns the text of every msgs/*.lcm, for the run-time decoder.
file(GLOB _files ${SCHEMA_DIR}/*.lcm)
list(SORT _files)
set(_body "")
foreach(f ${_files})
  file(READ ${f} _text)
  get_filename_component(_name ${f} NAME)
  string(APPEND _body "    {\"${_name}\", R\"tunesim_lcm(${_text})tunesim_lcm\"},\n")
endforeach()
file(WRITE ${OUT}.tmp "// Generated from msgs/*.lcm by msgs/embed_schemas.cmake; do not edit.\n#include <utility>\n#include <vector>\n\nnamespace tunesim::msgs {\nconst std::vector<std::pair<const char*, const char*>>& embedded_lcm_schemas() {\n  static const std::vector<std::pair<const char*, const char*>> k = {\n${_body}  };\n  return k;\n}\n}  // namespace tunesim::msgs\n")
execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different ${OUT}.tmp ${OUT})
