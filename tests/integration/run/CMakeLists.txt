# `fgctl run` over real DDS, each test in its own private network namespace (fg_dds_test).
fg_dds_test(fgctl_run_test LABEL integration TIMEOUT 300 SOURCES fgctl_run_test.cc LIBS fg_topic_record fg_proto)
target_compile_definitions(fgctl_run_test PRIVATE FG_FGCTL="$<TARGET_FILE:fgctl>" FG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(fgctl_run_test fgctl cyclone_pingpong)
fg_dds_test(arrival_run_test LABEL integration TIMEOUT 300 SOURCES arrival_run_test.cc LIBS fg_proto)
target_compile_definitions(arrival_run_test PRIVATE FG_FGCTL="$<TARGET_FILE:fgctl>" FG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(arrival_run_test fgctl)
fg_dds_test(forged_states_test LABEL integration TIMEOUT 300 SOURCES forged_states_test.cc LIBS fg_proto)
target_compile_definitions(forged_states_test PRIVATE FG_FGCTL="$<TARGET_FILE:fgctl>" FG_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                      FG_DDS_PROBE="$<TARGET_FILE:dds_probe>")
add_dependencies(forged_states_test fgctl dds_probe)
fg_dds_test(supervision_test LABEL integration TIMEOUT 300 SOURCES supervision_test.cc LIBS fg_proto)
target_compile_definitions(supervision_test PRIVATE FG_FGCTL="$<TARGET_FILE:fgctl>" FG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(supervision_test fgctl)
