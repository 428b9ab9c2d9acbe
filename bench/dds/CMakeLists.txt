fg_benchmark(dds_roundtrip_bench SOURCES dds_roundtrip_bench.cc LIBS fg_dds)
