# tunesim_transport: the Bus interface with LCM and Cyclone DDS implementations. The DDS
# envelope type is compiled from tunesim_envelope.idl by idlc at build time.
find_package(CycloneDDS REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)
find_package(OpenSSL REQUIRED)  # libcrypto: HMAC-SHA256 and RAND_bytes for message authentication

idlc_generate(TARGET tunesim_dds_envelope FILES ${CMAKE_CURRENT_SOURCE_DIR}/tunesim_envelope.idl)
set_target_properties(tunesim_dds_envelope PROPERTIES POSITION_INDEPENDENT_CODE ON)

file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(tunesim_transport STATIC ${_srcs})
get_filename_component(_repo_root ${CMAKE_CURRENT_SOURCE_DIR}/../.. ABSOLUTE)
target_include_directories(tunesim_transport PUBLIC ${_repo_root})
target_link_libraries(tunesim_transport
  PUBLIC PkgConfig::LCM Threads::Threads tunesim_msgs_schema
  PRIVATE tunesim_dds_envelope CycloneDDS::ddsc OpenSSL::Crypto)
