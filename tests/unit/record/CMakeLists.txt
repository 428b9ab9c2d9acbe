fg_unit_test(record_test SOURCES topic_record_test.cc LIBS fg_topic_record)
fg_unit_test(run_outputs_test SOURCES run_outputs_test.cc LIBS fg_record)
