fg_unit_test(rate_window_test SOURCES rate_window_test.cc ${CMAKE_SOURCE_DIR}/services/fgctl/rate_window.cc)
fg_unit_test(process_test SOURCES process_test.cc ${CMAKE_SOURCE_DIR}/services/fgctl/process.cc)
