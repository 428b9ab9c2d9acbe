fg_unit_test(rate_window_test SOURCES rate_window_test.cc ${CMAKE_SOURCE_DIR}/services/fgctl/rate_window.cc)
fg_unit_test(process_test SOURCES process_test.cc ${CMAKE_SOURCE_DIR}/services/fgctl/process.cc)
fg_unit_test(domain_claim_test SOURCES domain_claim_test.cc ${CMAKE_SOURCE_DIR}/services/fgctl/domain_claim.cc LIBS fg_dds)
fg_unit_test(supervisor_test SOURCES supervisor_test.cc ${CMAKE_SOURCE_DIR}/services/fgctl/supervisor.cc)
