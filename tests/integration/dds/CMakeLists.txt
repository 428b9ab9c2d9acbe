# DDS integration tests: each runs in its own private network namespace (fg_dds_test) on its own
# domain id (dds_test_support.h), over both vendors and across them.
fg_dds_test(dds_round_trip_test LABEL integration SOURCES round_trip_test.cc LIBS fg_dds fg_dds_test_samples)
fg_dds_test(dds_config_test LABEL integration SOURCES config_test.cc LIBS fg_dds fg_dds_test_samples)
target_compile_definitions(dds_config_test PRIVATE FG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
