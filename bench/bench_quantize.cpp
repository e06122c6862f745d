/// Benchmarks of engine/quantize on every shared MC3D sample ($HEXCOLLAPSE_DATA, else
/// <repo>/../shared/data/mc3d-samples; read + build once per model, untimed):
///
///   BM_quantize/<model>          quantize(coarsest): Cbc integer programs + separation rounds + validation
///   BM_quantize_hexes/<model>    quantize(--hexes 10000)
///   BM_check_quantization/<model> check_quantization of the coarsest result (check_tmesh + separation)
///
/// Time is this thread's CPU time (bench_clock.hpp; Cbc runs single-threaded in this thread). Counters:
/// arcs, rounds (integer programs), cuts, hexes and the zero counts of the result.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "bench_clock.hpp"
#include "bench_data.hpp"
#include "cli/quantize_cmd.hpp"
#include "core/str.hpp"
#include "quantize/check_quantization.hpp"
#include "quantize/quantize.hpp"

namespace {

namespace fs = std::filesystem;
using namespace hexc;
using bench::now_seconds;

using bench::samples;
using bench::samples_dir;

/// The built model of a sample, made once.
Model& model(const fs::path& file) {
    static std::map<fs::path, std::unique_ptr<Model>> cache;
    auto& m = cache[file];
    if (!m) m = cli::read_model(file.string());
    return *m;
}

void counters(benchmark::State& state, const Complex& cx, const QuantizeStats& st) {
    state.counters["arcs"] = cx.n_arcs();
    state.counters["rounds"] = st.rounds;
    state.counters["cuts"] = st.cuts;
    state.counters["hexes"] = static_cast<double>(st.zeros.hexes);
    state.counters["zero_blocks"] = st.zeros.blocks;
    state.counters["zero_patches"] = st.zeros.patches;
    state.counters["zero_arcs"] = st.zeros.arcs;
}

void run_quantize(benchmark::State& state, const fs::path& file, QuantizeOptions opt) {
    Model& md = model(file);
    QuantizeStats st;
    for (auto _ : state) {
        const double t0 = now_seconds();
        st = quantize(md.cx, opt);
        state.SetIterationTime(now_seconds() - t0);
    }
    counters(state, md.cx, st);
}

void run_check(benchmark::State& state, const fs::path& file) {
    Model& md = model(file);
    const QuantizeStats st = quantize(md.cx, {});
    for (auto _ : state) {
        const double t0 = now_seconds();
        const auto v = check_quantization(md.cx);
        state.SetIterationTime(now_seconds() - t0);
        if (!v.empty()) state.SkipWithError("the quantization does not validate");
    }
    counters(state, md.cx, st);
}

[[maybe_unused]] const bool registered = [] {
    const auto all = samples();
    if (all.empty()) {
        benchmark::RegisterBenchmark("BM_quantize/no_samples", [](benchmark::State& s) {
            static const std::string msg = str("no MC3D samples under ", samples_dir().string(), " (set HEXCOLLAPSE_DATA)");
            s.SkipWithError(msg.c_str());
        });
        return false;
    }
    for (const auto& [name, file] : all) {
        const fs::path f = file;
        benchmark::RegisterBenchmark(str("BM_quantize/", name).c_str(), [f](benchmark::State& s) { run_quantize(s, f, {}); })
            ->UseManualTime()
            ->Unit(benchmark::kMillisecond);
    }
    for (const auto& [name, file] : all) {
        const fs::path f = file;
        QuantizeOptions o;
        o.mode = QuantizeOptions::Mode::hexes;
        o.hexes = 10000;
        benchmark::RegisterBenchmark(str("BM_quantize_hexes/", name).c_str(), [f, o](benchmark::State& s) { run_quantize(s, f, o); })
            ->UseManualTime()
            ->Unit(benchmark::kMillisecond);
    }
    for (const auto& [name, file] : all) {
        const fs::path f = file;
        benchmark::RegisterBenchmark(str("BM_check_quantization/", name).c_str(), [f](benchmark::State& s) { run_check(s, f); })
            ->UseManualTime()
            ->Unit(benchmark::kMillisecond);
    }
    return true;
}();

}  // namespace
