/// Read + build on every shared MC3D sample: BM_read_build/<model> runs io::read_hexex (exact parameters
/// kept) and build_complex (exact transitions, singular edges, blocks, patches, arcs, nodes, flags,
/// critical cells, the embedding) — the first two stages of every real run. Samples are found through
/// $HEXCOLLAPSE_DATA, else <repo>/../shared/data; none found: nothing is registered. Counters: tets,
/// read_ms and build_ms per run (thread CPU time), blocks/patches/arcs/nodes of the built complex.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "bench_clock.hpp"
#include "bench_data.hpp"
#include "io/build_model.hpp"
#include "io/hexex.hpp"

namespace {

namespace fs = std::filesystem;
using namespace hexc;
using bench::now_seconds;

void BM_read_build(benchmark::State& state, const fs::path& file) {
    double read_s = 0, build_s = 0;
    std::unique_ptr<Model> md;
    for (auto _ : state) {
        const double t0 = now_seconds();
        io::HexexModel hm = io::read_hexex(file);
        const double t1 = now_seconds();
        md = io::build_model(hm);
        const double t2 = now_seconds();
        read_s += t1 - t0;
        build_s += t2 - t1;
        state.SetIterationTime(t2 - t0);
        benchmark::DoNotOptimize(md.get());
    }
    const double n = static_cast<double>(state.iterations());
    state.counters["tets"] = md->mesh.n_tets();
    state.counters["read_ms"] = 1e3 * read_s / n;
    state.counters["build_ms"] = 1e3 * build_s / n;
    state.counters["blocks"] = md->cx.n_blocks();
    state.counters["patches"] = md->cx.n_patches();
    state.counters["arcs"] = md->cx.n_arcs();
    state.counters["nodes"] = md->cx.n_nodes();
}

/// The model name of a sample file: its stem without the "_MC" suffix.
std::string model_name(const fs::path& p) {
    std::string s = p.stem().string();
    if (s.size() > 3 && s.ends_with("_MC")) s.resize(s.size() - 3);
    return s;
}

const bool registered = [] {
    std::vector<fs::path> files;
    std::error_code ec;
    const fs::path root = bench::data_root() / "mc3d-samples";
    if (fs::is_directory(root, ec))
        for (const auto& e : fs::recursive_directory_iterator(root, ec))
            if (e.is_regular_file() && e.path().extension() == ".hexex") files.push_back(e.path());
    std::sort(files.begin(), files.end());  // a stable order across runs
    for (const fs::path& f : files)
        benchmark::RegisterBenchmark(("BM_read_build/" + model_name(f)).c_str(), BM_read_build, f)
            ->UseManualTime()
            ->Unit(benchmark::kMillisecond);
    return true;
}();

}  // namespace
