fg_unit_test(perception_loop_test SOURCES perception_loop_test.cc LIBS fg_perception_service)
target_compile_definitions(perception_loop_test PRIVATE FG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
