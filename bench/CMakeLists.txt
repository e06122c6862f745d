# Google Benchmark programs (libbenchmark-dev). Build with -DCMAKE_BUILD_TYPE=Release, then e.g.
#   hexcollapse_bench --benchmark_min_time=0.5 --benchmark_format=json > bench/results/mesh_ops.json
#   /usr/bin/python3 bench/plot_bench.py bench/results/mesh_ops.json bench/results/mesh_ops.png
# Dataset runs over the MC3D samples (hexcollapse collapse/mesh per model, scale ladder): bench/run_dataset,
# then bench/report_dataset.py for the table and plots (README, "Dataset runs").
add_executable(hexcollapse_bench
  bench_main.cpp
  bench_mesh.cpp
  bench_embedding.cpp
  bench_shift.cpp
  bench_collapse.cpp
)
target_link_libraries(hexcollapse_bench PRIVATE hexc_engine benchmark::benchmark hexc_warnings)
# bench_io: the .hexex reader and 1:8 refinement on the largest shared sample (data via $HEXCOLLAPSE_DATA,
# else HEXC_REPO_ROOT/../shared/data).
target_sources(hexcollapse_bench PRIVATE bench_io.cpp bench_build.cpp)
target_link_libraries(hexcollapse_bench PRIVATE hexc_io)
target_compile_definitions(hexcollapse_bench PRIVATE HEXC_REPO_ROOT="${PROJECT_SOURCE_DIR}")
# bench_quantize: engine/quantize on every shared sample (coarsest, 10000 hexes, the validator).
target_sources(hexcollapse_bench PRIVATE bench_quantize.cpp)
target_link_libraries(hexcollapse_bench PRIVATE hexc_cli)
# bench_igm: time per stage of read -> build -> igm -> hex extraction on the zero-free shared samples.
target_sources(hexcollapse_bench PRIVATE bench_igm.cpp)
# bench_remesh: engine/remesh on every shared sample after its collapse, against the collapse's time.
target_sources(hexcollapse_bench PRIVATE bench_remesh.cpp)
# ops_callgrind: a fixed workload of one mesh operation for callgrind instruction counts (README, Performance).
add_executable(ops_callgrind ops_callgrind.cpp)
target_link_libraries(ops_callgrind PRIVATE hexc_engine hexc_warnings)
