# tunesim_transport: the Bus interface with LCM and Cyclone DDS implementations. The typed DDS
# topics' IDL and sample layout table are generated from msgs/*.lcm by tunesim-lcm-to-idl and
# compiled by idlc at build time (build tree: sim_server/transport/tunesim_types.{idl,h,c}); the
# envelope type for other bytes is compiled from tunesim_envelope.idl.
find_package(CycloneDDS REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
find_package(OpenSSL REQUIRED)  # libcrypto: HMAC-SHA256 and RAND_bytes for message authentication

idlc_generate(TARGET tunesim_dds_envelope FILES ${CMAKE_CURRENT_SOURCE_DIR}/tunesim_envelope.idl)
set_target_properties(tunesim_dds_envelope PROPERTIES POSITION_INDEPENDENT_CODE ON)

set(TUNESIM_TYPES_IDL ${CMAKE_CURRENT_BINARY_DIR}/tunesim_types.idl CACHE INTERNAL "generated IDL of msgs/*.lcm")
set(_types_table ${CMAKE_CURRENT_BINARY_DIR}/tunesim_types_table.cpp)
add_custom_command(OUTPUT ${TUNESIM_TYPES_IDL} ${_types_table}
  COMMAND tunesim-lcm-to-idl --idl ${TUNESIM_TYPES_IDL} --cpp ${_types_table} --c-header tunesim_types.h
          ${TUNESIM_LCM_FILES}
  DEPENDS tunesim-lcm-to-idl ${TUNESIM_LCM_FILES}
  COMMENT "tunesim-lcm-to-idl: typed DDS IDL and layout table from msgs/*.lcm")
idlc_generate(TARGET tunesim_dds_types FILES ${TUNESIM_TYPES_IDL})
set_target_properties(tunesim_dds_types PROPERTIES POSITION_INDEPENDENT_CODE ON)

file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(tunesim_transport STATIC ${_srcs} ${_types_table} ${CMAKE_CURRENT_SOURCE_DIR}/dds_type_guard.c)
# dds_type_guard.c replaces two libddsc functions for libddsc itself (Cyclone 0.10 crashes on
# foreign type objects otherwise): the executable must export them so that they interpose.
target_link_options(tunesim_transport INTERFACE
  "LINKER:--export-dynamic-symbol=ddsi_xt_validate" "LINKER:--export-dynamic-symbol=ddsi_type_unref_locked"
  "LINKER:--export-dynamic-symbol=ddsi_xt_type_init_impl" "LINKER:--export-dynamic-symbol=ddsi_xt_type_fini")
get_filename_component(_repo_root ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
target_include_directories(tunesim_transport PUBLIC ${_repo_root})
target_link_libraries(tunesim_transport
  PUBLIC PkgConfig::LCM Threads::Threads tunesim_msgs_schema
  PRIVATE tunesim_dds_envelope tunesim_dds_types CycloneDDS::ddsc OpenSSL::Crypto ${CMAKE_DL_LIBS})
