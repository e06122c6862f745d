/// hexcollapse_bench: Google Benchmark driver. Adds the build type and the clock to the context block so
/// a JSON file says how it was measured. Own flag: --hexc_wall_clock (see bench_clock.hpp).
#include <benchmark/benchmark.h>

#include <cstring>

#include "bench_clock.hpp"

int main(int argc, char** argv) {
    int n = 1;
    for (int i = 1; i < argc; ++i) {
        if (std::strcmp(argv[i], "--hexc_wall_clock") == 0)
            hexc::bench::use_wall_clock() = true;
        else
            argv[n++] = argv[i];
    }
    argc = n;
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::AddCustomContext("hexc_clock", hexc::bench::use_wall_clock() ? "wall (steady_clock)"
                                                                          : "thread CPU time");
#ifdef NDEBUG
    benchmark::AddCustomContext("hexc_asserts", "off (NDEBUG)");
#else
    benchmark::AddCustomContext("hexc_asserts", "on: timings are not representative");
#endif
#ifdef HEXC_EXPENSIVE_CHECKS
    benchmark::AddCustomContext("hexc_expensive_checks", "on: timings are not representative");
#endif
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
