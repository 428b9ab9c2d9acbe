fg_benchmark(dds_roundtrip_bench SOURCES dds_roundtrip_bench.cc LIBS fg_dds)
# The far end of dds_roundtrip_bench, started by it (a process of its own, as ddsperf's pong).
add_executable(dds_echo dds_echo.cc)
target_link_libraries(dds_echo PRIVATE fg_dds)
fg_strict(dds_echo)
set_target_properties(dds_echo PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
add_dependencies(dds_roundtrip_bench dds_echo)
# The vendor's own round trip for the same messages and QoS, through Cyclone DDS's C API alone.
add_executable(cyclone_pingpong cyclone_pingpong.cc)
target_link_libraries(cyclone_pingpong PRIVATE fg_dds_cyclonedds fg_dds_cyclonedds_types)
fg_strict(cyclone_pingpong)
set_target_properties(cyclone_pingpong PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
# The same for Fast DDS, through its DDS API alone (the backend's participant and QoS mapping).
add_executable(fastdds_pingpong fastdds_pingpong.cc)
target_link_libraries(fastdds_pingpong PRIVATE fg_dds_fastdds fg_dds_fastdds_types fastrtps fastcdr)
fg_strict(fastdds_pingpong)
set_target_properties(fastdds_pingpong PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
