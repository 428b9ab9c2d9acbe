# System tests: the real binaries, started as processes.
add_executable(fgctl_sim_test fgctl_sim_test.cc)
target_link_libraries(fgctl_sim_test PRIVATE fg_proto GTest::gtest GTest::gtest_main)
fg_strict(fgctl_sim_test)
target_compile_definitions(fgctl_sim_test PRIVATE FG_FGCTL="$<TARGET_FILE:fgctl>" FG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
set_target_properties(fgctl_sim_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_dependencies(fgctl_sim_test fgctl)
gtest_discover_tests(fgctl_sim_test PROPERTIES LABELS system DISCOVERY_TIMEOUT 60)

add_executable(arrival_scenarios_test arrival_scenarios_test.cc)
target_link_libraries(arrival_scenarios_test PRIVATE fg_proto GTest::gtest GTest::gtest_main)
fg_strict(arrival_scenarios_test)
target_compile_definitions(arrival_scenarios_test PRIVATE FG_FGCTL="$<TARGET_FILE:fgctl>" FG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
set_target_properties(arrival_scenarios_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_dependencies(arrival_scenarios_test fgctl)
gtest_discover_tests(arrival_scenarios_test PROPERTIES LABELS system DISCOVERY_TIMEOUT 60)

# scripts/report.py on a fresh `fgctl sim` run; skipped (77) when /usr/bin/python3 lacks matplotlib.
add_test(NAME report_figures
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report_test.sh $<TARGET_FILE:fgctl> ${CMAKE_SOURCE_DIR})
set_tests_properties(report_figures PROPERTIES LABELS system SKIP_RETURN_CODE 77 TIMEOUT 120)

# `fgctl bench table1` on a short variant of Fig. 3 (N = 5, 10; 4 s): files, columns, zero violations.
add_test(NAME bench_table1
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench_table1_test.sh $<TARGET_FILE:fgctl> ${CMAKE_SOURCE_DIR})
set_tests_properties(bench_table1 PROPERTIES LABELS system TIMEOUT 120)

# bench/dds's own-API round trips (cyclone_pingpong, fastdds_pingpong): usage errors, and 50 round
# trips per vendor and delivery in a private network namespace (domains 130-133).
add_test(NAME dds_pingpong
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/dds_pingpong_test.sh ${CMAKE_BINARY_DIR}/bench ${CMAKE_SOURCE_DIR})
set_tests_properties(dds_pingpong PROPERTIES LABELS system TIMEOUT 120)

# Every C++ source formatted as .clang-format says (scripts/format.sh --check).
add_test(NAME source_format COMMAND bash ${CMAKE_SOURCE_DIR}/scripts/format.sh --check)
set_tests_properties(source_format PROPERTIES LABELS system TIMEOUT 300)

# The layering of docs/ARCHITECTURE.md on every include of common/ and services/.
add_test(NAME source_layering COMMAND python3 ${CMAKE_SOURCE_DIR}/scripts/check_layering.py ${CMAKE_SOURCE_DIR})
set_tests_properties(source_layering PROPERTIES LABELS system TIMEOUT 60)
