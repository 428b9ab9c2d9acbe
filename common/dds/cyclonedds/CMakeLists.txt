# The Cyclone DDS backend. idlc turns idl/fg_msgs.idl into C types in the build tree at build time
# (nothing generated is committed); they are compiled as C (idlc's output is not valid C++) and
# included as "cyclonedds_gen/fg_msgs.h" inside extern "C" (cyclone_types.h).
find_program(FG_IDLC idlc REQUIRED)
set(FG_CYCLONE_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(FG_CYCLONE_GEN_OUT ${FG_CYCLONE_GEN_DIR}/cyclonedds_gen)
add_custom_command(
  OUTPUT ${FG_CYCLONE_GEN_OUT}/fg_msgs.c ${FG_CYCLONE_GEN_OUT}/fg_msgs.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${FG_CYCLONE_GEN_OUT}
  COMMAND ${FG_IDLC} -o ${FG_CYCLONE_GEN_OUT} ${FG_MSGS_IDL}
  DEPENDS ${FG_MSGS_IDL} ${FG_IDLC}
  COMMENT "idlc: C types of fg_msgs.idl for Cyclone DDS"
  VERBATIM)

# The generated C types alone: the backend, and tests that write raw wire samples through the C API.
add_library(fg_dds_cyclonedds_types STATIC ${FG_CYCLONE_GEN_OUT}/fg_msgs.c)
target_include_directories(fg_dds_cyclonedds_types PUBLIC ${FG_CYCLONE_GEN_DIR})
target_link_libraries(fg_dds_cyclonedds_types PUBLIC CycloneDDS::ddsc)
set_target_properties(fg_dds_cyclonedds_types PROPERTIES LINKER_LANGUAGE C)

add_library(fg_dds_cyclonedds STATIC cyclone_participant.cc cyclone_convert.cc cyclone_domain.cc cyclone_discovery.cc cyclone_log.cc)
target_link_libraries(fg_dds_cyclonedds PUBLIC fg_dds_core PRIVATE fg_dds_cyclonedds_types)
# DDS Security's builtin plugins: Debian's libddsc0debian puts them in a directory of their own.
find_path(FG_CYCLONE_SECURITY_DIR libdds_security_auth.so
          HINTS ${CMAKE_INSTALL_PREFIX}/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian
                /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}
          REQUIRED)
target_compile_definitions(fg_dds_cyclonedds PRIVATE FG_CYCLONE_SECURITY_DIR="${FG_CYCLONE_SECURITY_DIR}")
fg_strict(fg_dds_cyclonedds)
