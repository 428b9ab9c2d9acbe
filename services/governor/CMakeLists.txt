add_executable(fg_governor main.cc dds_nmpc_client.cc state_sequence.cc)
target_link_libraries(fg_governor PRIVATE fg_service_common)
fg_strict(fg_governor)
