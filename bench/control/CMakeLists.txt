fg_benchmark(governor_bench SOURCES governor_bench.cc LIBS fg_config fg_control)
target_compile_definitions(governor_bench PRIVATE FG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
fg_benchmark(sqp_step_bench SOURCES sqp_step_bench.cc LIBS fg_config fg_control)
target_compile_definitions(sqp_step_bench PRIVATE FG_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
