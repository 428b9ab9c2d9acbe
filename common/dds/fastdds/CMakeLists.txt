# fg_dds_fastdds: the Fast DDS backend of the vendor-neutral API (common/dds/participant.h).
#
# fastddsgen turns idl/fg_msgs.idl into C++ types and *PubSubType type supports at build time, in
# the build tree only. They are compiled into their own library without the project's
# warnings-as-errors (generated code), and their headers are SYSTEM includes of the backend, so the
# backend's own sources keep fg_strict. qualify_bounds.cmake fixes one fastddsgen 2.3.0 bug in the
# output. The vendor's headers are included by these sources only (common/dds/participant.h is
# vendor-neutral).
set(FG_FASTDDS_GEN_ROOT ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(FG_FASTDDS_GEN_DIR ${FG_FASTDDS_GEN_ROOT}/fastdds_msgs)
set(FG_FASTDDS_GEN_SOURCES
  ${FG_FASTDDS_GEN_DIR}/fg_msgs.cxx
  ${FG_FASTDDS_GEN_DIR}/fg_msgsPubSubTypes.cxx)
set(FG_FASTDDS_GEN_HEADERS
  ${FG_FASTDDS_GEN_DIR}/fg_msgs.h
  ${FG_FASTDDS_GEN_DIR}/fg_msgsPubSubTypes.h)

find_program(FASTDDSGEN fastddsgen REQUIRED)
add_custom_command(
  OUTPUT ${FG_FASTDDS_GEN_SOURCES} ${FG_FASTDDS_GEN_HEADERS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${FG_FASTDDS_GEN_DIR}
  COMMAND ${FASTDDSGEN} -replace -d ${FG_FASTDDS_GEN_DIR} ${FG_MSGS_IDL}
  COMMAND ${CMAKE_COMMAND} -DFILE=${FG_FASTDDS_GEN_DIR}/fg_msgs.cxx -P ${CMAKE_CURRENT_SOURCE_DIR}/qualify_bounds.cmake
  DEPENDS ${FG_MSGS_IDL} ${FASTDDSGEN} ${CMAKE_CURRENT_SOURCE_DIR}/qualify_bounds.cmake
  COMMENT "fastddsgen: Fast DDS types from fg_msgs.idl"
  VERBATIM)

add_library(fg_dds_fastdds_types STATIC ${FG_FASTDDS_GEN_SOURCES} ${FG_FASTDDS_GEN_HEADERS})
target_include_directories(fg_dds_fastdds_types SYSTEM PUBLIC ${FG_FASTDDS_GEN_ROOT})
target_link_libraries(fg_dds_fastdds_types PUBLIC fastrtps fastcdr)

add_library(fg_dds_fastdds STATIC
  conversions.cc
  qos_mapping.cc
  participant_qos.cc
  participant_core.cc
  discovery.cc
  entities.cc
  participant.cc)
target_link_libraries(fg_dds_fastdds PUBLIC fg_dds_core PRIVATE fg_dds_fastdds_types fastrtps fastcdr tinyxml2::tinyxml2)
fg_strict(fg_dds_fastdds)
