fg_unit_test(answer_faults_test SOURCES answer_faults_test.cc ${CMAKE_SOURCE_DIR}/services/nmpc/answer_faults.cc
             LIBS fg_service_common)
