# Scenario/config, run summary and record formats as protobuf; generated code lives in the build tree.
protobuf_generate_cpp(FG_PROTO_SRCS FG_PROTO_HDRS scenario.proto run_summary.proto record.proto)
add_library(fg_proto STATIC ${FG_PROTO_SRCS} ${FG_PROTO_HDRS})
target_link_libraries(fg_proto PUBLIC protobuf::libprotobuf)
target_include_directories(fg_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/..)
set_target_properties(fg_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)
