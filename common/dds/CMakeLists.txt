# fg_dds: the vendor-neutral API (participant.h, messages.h) with both backends linked in; the
# vendor is picked at run time. Each backend generates its vendor's types from idl/fg_msgs.idl in
# the build tree.
#   fg_dds_core        names, QoS table (qos.h), validation (validate.h), config file checks
#                      (config_file.h), the DDS Security keystore (keystore.h): what both backends use
#   fg_dds_cyclonedds  the Cyclone DDS backend (cyclonedds/), links fg_dds_core
#   fg_dds_fastdds     the Fast DDS backend (fastdds/), links fg_dds_core
#   fg_dds             Participant::create, dispatching to the backends (backend_factory.h)
find_package(CycloneDDS REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
set(FG_MSGS_IDL ${CMAKE_SOURCE_DIR}/idl/fg_msgs.idl)

add_library(fg_dds_core STATIC names.cc qos.cc validate.cc discovery.cc config_file.cc keystore.cc)
target_link_libraries(fg_dds_core PRIVATE tinyxml2::tinyxml2)
fg_strict(fg_dds_core)

add_subdirectory(cyclonedds)
add_subdirectory(fastdds)

add_library(fg_dds STATIC participant.cc)
target_link_libraries(fg_dds PUBLIC fg_dds_core fg_dds_cyclonedds fg_dds_fastdds)
fg_strict(fg_dds)
