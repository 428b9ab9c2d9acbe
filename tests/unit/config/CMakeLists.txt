fg_unit_test(config_test SOURCES scenario_test.cc LIBS fg_config)
target_compile_definitions(config_test PRIVATE FG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
