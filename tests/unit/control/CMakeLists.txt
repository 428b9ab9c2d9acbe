fg_unit_test(control_test SOURCES lqr_psc_test.cc dsm_test.cc inter_sample_test.cc trajectory_bounds_test.cc navigation_field_test.cc
             LIBS fg_control)
fg_unit_test(nmpc_test SOURCES sqp_test.cc fg_nmpc_split_test.cc fg_nmpc_restart_test.cc LIBS fg_control fg_config)
target_compile_definitions(nmpc_test PRIVATE FG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
fg_unit_test(arrival_test SOURCES arrival_test.cc LIBS fg_control)
fg_unit_test(hard_requests_test SOURCES hard_requests_test.cc LIBS fg_control fg_config)
target_compile_definitions(hard_requests_test PRIVATE FG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
