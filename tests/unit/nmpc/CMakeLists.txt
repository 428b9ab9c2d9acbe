fg_unit_test(answer_faults_test SOURCES answer_faults_test.cc LIBS fg_nmpc_service)
fg_unit_test(nmpc_service_test SOURCES nmpc_service_test.cc LIBS fg_nmpc_service)
target_compile_definitions(nmpc_service_test PRIVATE FG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
