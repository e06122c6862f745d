/// Background-mesh remeshing (engine/remesh, issue 10) on every shared MC3D sample after its collapse,
/// against the collapse's own time (the target: remeshing time <= the collapse's).
///
/// BM_remesh_real/<sample>   per iteration: read, coarsest quantization, collapse_zeros (check off; timed
///                           apart, counter collapse_ms), then remesh::remesh with the default options
///                           (manual time: the remeshing only, this thread's CPU time by default).
/// Counters: collapse_ms (0 for the zero-free samples, which are remeshed as read), remesh_per_collapse
/// (remesh time / collapse time; 0 without a collapse), ops (committed operations), worked_on (tets
/// popped and worked on), tets_in, tets_out, min_before, min_after (min dihedral angle, degrees).
#include <benchmark/benchmark.h>

#include "bench_clock.hpp"
#include "bench_data.hpp"
#include "cli/quantize_cmd.hpp"
#include "collapse/collapse.hpp"
#include "core/str.hpp"
#include "quantize/check_quantization.hpp"
#include "quantize/quantize.hpp"
#include "remesh/remesh.hpp"

namespace {

using namespace hexc;
using bench::now_seconds;

void BM_remesh_real(benchmark::State& state, const std::filesystem::path& file) {
    double collapse_s = 0, remesh_s = 0;
    remesh::RemeshStats rs;
    std::uint32_t tin = 0;
    for (auto _ : state) {
        auto md = cli::read_model(file.string());
        (void)quantize(md->cx, {});
        double dc = 0;
        if (zero_counts(md->cx).arcs > 0) {
            collapse::CollapseOptions opt;
            opt.check = collapse::CheckMode::off;
            collapse::CollapseStats st;
            const double t0 = now_seconds();
            const auto r = collapse::collapse_zeros(md->cx, &md->mesh, &md->emb, opt, st);
            dc = now_seconds() - t0;
            if (!r.ok) {
                state.SkipWithError(r.error.c_str());
                return;
            }
        }
        tin = md->mesh.n_tets();
        const double t1 = now_seconds();
        rs = remesh::remesh(md->mesh, md->emb);
        const double dr = now_seconds() - t1;
        state.SetIterationTime(dr);
        collapse_s += dc;
        remesh_s += dr;
    }
    const double n = static_cast<double>(state.iterations());
    state.counters["collapse_ms"] = 1e3 * collapse_s / n;
    state.counters["remesh_per_collapse"] = collapse_s > 0 ? remesh_s / collapse_s : 0;
    state.counters["ops"] = static_cast<double>(rs.ops());
    state.counters["worked_on"] = static_cast<double>(rs.pops);
    state.counters["tets_in"] = tin;
    state.counters["tets_out"] = rs.after.tets;
    state.counters["min_before"] = rs.before.min_dihedral;
    state.counters["min_after"] = rs.after.min_dihedral;
}

[[maybe_unused]] const bool registered = [] {
    for (const auto& [name, file] : bench::samples()) {
        const std::filesystem::path f = file;
        benchmark::RegisterBenchmark(str("BM_remesh_real/", name).c_str(),
                                     [f](benchmark::State& s) { BM_remesh_real(s, f); })
            ->UseManualTime()
            ->Unit(benchmark::kMillisecond)
            ->Iterations(3);
    }
    return true;
}();

}  // namespace
