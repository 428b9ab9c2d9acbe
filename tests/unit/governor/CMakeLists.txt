fg_unit_test(dds_nmpc_client_test SOURCES dds_nmpc_client_test.cc ${CMAKE_SOURCE_DIR}/services/governor/dds_nmpc_client.cc
             LIBS fg_service_common)
