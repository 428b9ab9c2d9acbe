add_library(fg_record STATIC run_outputs.cc)
target_link_libraries(fg_record PUBLIC fg_config fg_control fg_proto)
fg_strict(fg_record)

# Record files of DDS samples (idl/record.proto); needs only the message structs of common/dds.
add_library(fg_topic_record STATIC topic_record.cc)
target_link_libraries(fg_topic_record PUBLIC fg_proto)
target_compile_definitions(fg_topic_record PRIVATE FGNMPC_VERSION="${PROJECT_VERSION}")
fg_strict(fg_topic_record)
