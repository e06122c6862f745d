/// hexcollapse_bench: Google Benchmark driver. Adds the build type to the context block so a JSON file
/// says whether it came from an optimized, assert-free build.
#include <benchmark/benchmark.h>

int main(int argc, char** argv) {
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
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
