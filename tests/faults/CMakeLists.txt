# The fault-injection suite: `fgctl run` with faults injected (kills, freezes, restarts, a faulty
# NMPC, a late map), each trial in its own private network namespace (netns_run.sh, nested inside
# the test's own), domains 180..232. Label `faults`; bounded in time; seeds printed.
fg_dds_test(fault_suite_test LABEL faults TIMEOUT 900 SOURCES fault_suite_test.cc LIBS fg_topic_record fg_proto)
target_compile_definitions(fault_suite_test PRIVATE FG_FGCTL="$<TARGET_FILE:fgctl>" FG_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                                    FG_NETNS_RUN="${FG_NETNS_RUN}" FG_FAULT_TABLE_FILE="${CMAKE_CURRENT_BINARY_DIR}/fault_table.md")
add_dependencies(fault_suite_test fgctl)
