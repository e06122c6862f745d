/// Whole collapse runs (engine/collapse) on generated conforming grids (engine/synth: `conforming`, about
/// 64 blocks: 4 x 4 x 4) under a quantization with one zero slab across the grid, so a quarter of the
/// blocks have zero volume.
///
/// BM_collapse_generated/tets:T   per iteration: one collapse_zeros of a freshly generated model (the
///                                generation is not timed), check off, de-refinement on.
/// BM_collapse_dry/tets:T         the same run without the mesh (connectivity only, Sec. 4.1 + 6.2).
/// Counters: ops_per_s (collapse operators per second of the run), ops (operators per run),
/// zero_blocks (share of the input's blocks with zero volume), splits_per_op and collapses_per_op (refinement splits and de-refinement edge collapses
/// per operator), rule_I .. rule_IV (the splits by refinement rule of App. A.2, ShiftStats::by_rule, per
/// operator; BM_collapse_real: per run), tets_in, tets_out. One iteration per run at 10^5 and 10^6 tets.
#include <benchmark/benchmark.h>

#include <array>

#include "bench_clock.hpp"
#include "bench_data.hpp"
#include "cli/quantize_cmd.hpp"
#include "core/str.hpp"
#include "quantize/quantize.hpp"
#include "collapse/collapse.hpp"
#include "quantize/check_quantization.hpp"
#include "synth/tmesh_gen.hpp"

namespace {

using namespace hexc;
using bench::now_seconds;

synth::GeneratedTMesh make(std::uint32_t tets) {
    synth::TMeshOptions o;
    o.blocks = 64;
    o.target_tets = tets;
    o.seed = 3;
    o.conforming = true;
    auto g = synth::generate_tmesh(o);
    // one zero slab across the grid: a quarter of the 4x4x4 blocks have zero volume
    std::array<std::vector<std::int32_t>, 3> map;
    for (int k = 0; k < 3; ++k) {
        for (std::size_t i = 0; i < g.info.coords[k].size(); ++i) map[k].push_back(static_cast<std::int32_t>(i));
        if (k == 0 && map[k].size() > 3)
            for (std::size_t i = 2; i < map[k].size(); ++i) map[k][i] -= 1;
    }
    synth::quantization_from_maps(g.info, g.model->cx, map);
    return g;
}

/// rule_I .. rule_IV: the splits by refinement rule, per `per` (operators, or 1 for one run).
void set_rule_counters(benchmark::State& state, const std::array<std::uint64_t, 4>& by_rule, std::uint64_t per) {
    static constexpr std::array<const char*, 4> names{"rule_I", "rule_II", "rule_III", "rule_IV"};
    for (int k = 0; k < 4; ++k)
        state.counters[names[k]] = static_cast<double>(by_rule[k]) / static_cast<double>(std::max<std::uint64_t>(1, per));
}

void run(benchmark::State& state, bool with_mesh) {
    const auto tets = static_cast<std::uint32_t>(state.range(0));
    double total_s = 0;
    std::uint64_t ops = 0, splits = 0, collapses = 0, merges = 0, runs = 0, tin = 0, tout = 0;
    std::array<std::uint64_t, 4> by_rule{};
    double zero_share = 0;
    for (auto _ : state) {
        state.PauseTiming();
        auto g = make(tets);
        Model& md = *g.model;
        const ZeroCounts z = zero_counts(md.cx);
        zero_share = static_cast<double>(z.blocks) / md.cx.n_blocks();
        tin = md.mesh.n_tets();
        state.ResumeTiming();
        collapse::CollapseOptions opt;
        opt.check = collapse::CheckMode::off;
        collapse::CollapseStats st;
        const double t0 = now_seconds();
        const auto r = collapse::collapse_zeros(md.cx, with_mesh ? &md.mesh : nullptr, with_mesh ? &md.emb : nullptr, opt, st);
        total_s += now_seconds() - t0;
        if (!r.ok) {
            state.SkipWithError(r.error.c_str());
            return;
        }
        ops += st.arc_collapses + st.patch_collapses + st.block_collapses;
        splits += st.shift.edge_splits + st.shift.face_splits + st.shift.tet_splits;
        collapses += st.shift.collapses;
        merges += st.shift.node_merges;
        for (int k = 0; k < 4; ++k) by_rule[k] += st.shift.by_rule[k];
        tout = md.mesh.n_tets();
        ++runs;
    }
    state.counters["ops_per_s"] = static_cast<double>(ops) / total_s;
    state.counters["ops"] = static_cast<double>(ops) / static_cast<double>(runs);
    state.counters["zero_blocks"] = zero_share;
    state.counters["splits_per_op"] = static_cast<double>(splits) / static_cast<double>(std::max<std::uint64_t>(1, ops));
    state.counters["collapses_per_op"] = static_cast<double>(collapses) / static_cast<double>(std::max<std::uint64_t>(1, ops));
    state.counters["node_merges_per_run"] = static_cast<double>(merges) / static_cast<double>(std::max<std::uint64_t>(1, runs));
    set_rule_counters(state, by_rule, ops);
    state.counters["tets_in"] = static_cast<double>(tin);
    state.counters["tets_out"] = static_cast<double>(tout);
}

void BM_collapse_generated(benchmark::State& state) { run(state, true); }
void BM_collapse_dry(benchmark::State& state) { run(state, false); }

/// `node_merge`, `patch_merge`: CollapseOptions' (BM_collapse_real_shifts runs the paper's
/// NODEARCPATCHSHIFT and zipper everywhere, BM_collapse_real_nodemerge node merges only, for comparison).
void BM_collapse_real(benchmark::State& state, const std::filesystem::path& file, bool node_merge, bool patch_merge) {
    std::uint64_t ops = 0, splits = 0, merges = 0, pmerges = 0;
    std::array<std::uint64_t, 4> by_rule{};
    std::uint32_t tin = 0, tout = 0;
    double total_s = 0;
    for (auto _ : state) {
        auto md = cli::read_model(file.string());
        (void)quantize(md->cx, {});
        tin = md->mesh.n_tets();
        collapse::CollapseOptions opt;
        opt.check = collapse::CheckMode::off;
        opt.node_merge = node_merge;
        opt.patch_merge = patch_merge;
        collapse::CollapseStats st;
        const double t0 = now_seconds();
        const auto r = collapse::collapse_zeros(md->cx, &md->mesh, &md->emb, opt, st);
        const double dt = now_seconds() - t0;
        state.SetIterationTime(dt);
        total_s += dt;
        if (!r.ok) {
            state.SkipWithError(r.error.c_str());
            return;
        }
        ops = st.arc_collapses + st.patch_collapses + st.block_collapses + st.patch_bisections;
        splits = st.shift.edge_splits + st.shift.face_splits + st.shift.tet_splits;
        by_rule = st.shift.by_rule;
        merges = st.shift.node_merges;
        pmerges = st.shift.patch_merges;
        tout = md->mesh.n_tets();
    }
    state.counters["ops"] = static_cast<double>(ops);
    state.counters["splits"] = static_cast<double>(splits);
    state.counters["node_merges"] = static_cast<double>(merges);
    state.counters["patch_merges"] = static_cast<double>(pmerges);
    set_rule_counters(state, by_rule, 1);
    state.counters["tets_in"] = tin;
    state.counters["tets_out"] = tout;
}

[[maybe_unused]] const bool registered_real = [] {
    for (const auto& [name, file] : bench::samples()) {
        const std::filesystem::path f = file;
        for (const int merges : {2, 1, 0})
            benchmark::RegisterBenchmark(str(merges == 2   ? "BM_collapse_real/"
                                             : merges == 1 ? "BM_collapse_real_nodemerge/"
                                                           : "BM_collapse_real_shifts/",
                                             name)
                                             .c_str(),
                                         [f, merges](benchmark::State& s) { BM_collapse_real(s, f, merges > 0, merges > 1); })
                ->UseManualTime()
                ->Unit(benchmark::kMillisecond)
                ->Iterations(3);
    }
    return true;
}();

}  // namespace

BENCHMARK(BM_collapse_generated)->ArgName("tets")->Arg(10000)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_collapse_generated)->ArgName("tets")->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_collapse_dry)->ArgName("tets")->Arg(10000)->Unit(benchmark::kMillisecond)->Iterations(3);
