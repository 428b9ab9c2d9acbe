# Samples of every topic type, shared with tests/integration/dds.
add_library(fg_dds_test_samples STATIC samples.cc)
target_link_libraries(fg_dds_test_samples PUBLIC fg_dds_core)
fg_strict(fg_dds_test_samples)

fg_dds_test(dds_validate_test LABEL unit SOURCES validate_test.cc LIBS fg_dds_test_samples fg_dds_core)
fg_dds_test(dds_names_test LABEL unit SOURCES names_test.cc LIBS fg_dds)
fg_unit_test(dds_cyclone_log_test SOURCES cyclone_log_test.cc LIBS fg_dds_cyclonedds)
fg_dds_test(dds_config_file_test LABEL unit SOURCES config_file_test.cc LIBS fg_dds)
target_compile_definitions(dds_config_file_test PRIVATE FG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
