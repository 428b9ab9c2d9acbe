add_library(fg_record STATIC run_outputs.cc)
target_link_libraries(fg_record PUBLIC fg_config fg_control fg_proto)
fg_strict(fg_record)
