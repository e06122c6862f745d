# Google Benchmark programs (libbenchmark-dev). Build with -DCMAKE_BUILD_TYPE=Release, then e.g.
#   hexcollapse_bench --benchmark_min_time=0.5 --benchmark_format=json > bench/results/mesh_ops.json
#   /usr/bin/python3 bench/plot_bench.py bench/results/mesh_ops.json bench/results/mesh_ops.png
add_executable(hexcollapse_bench
  bench_main.cpp
  bench_mesh.cpp
  bench_embedding.cpp
)
target_link_libraries(hexcollapse_bench PRIVATE hexc_engine benchmark::benchmark hexc_warnings)
