fg_unit_test(record_test SOURCES topic_record_test.cc LIBS fg_topic_record)
