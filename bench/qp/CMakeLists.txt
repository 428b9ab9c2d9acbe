# Microbenchmarks of the structured QP solver.
fg_benchmark(qp_bench SOURCES qp_bench.cc LIBS fg_qp)
