# The governor's loop, its NMPC client and state sequence, a library so that its unit tests use them as built.
add_library(fg_governor_service STATIC governor_loop.cc dds_nmpc_client.cc state_sequence.cc)
target_link_libraries(fg_governor_service PUBLIC fg_service_common)
fg_strict(fg_governor_service)

add_executable(fg_governor main.cc)
target_link_libraries(fg_governor PRIVATE fg_governor_service)
fg_strict(fg_governor)
