fg_unit_test(plant_loops_test SOURCES plant_loops_test.cc LIBS fg_plant_service)
target_compile_definitions(plant_loops_test PRIVATE FG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
