/// The main shift operators on generated T-meshes (engine/synth, 20 blocks, features off).
///
/// BM_patch_shift/tets:T      per iteration: 256 patch_shift calls, each on a random interior patch
///                            across the tet on a random side of a random one of its faces;
/// BM_node_arc_patch_shift/tets:T  per iteration: 64 node_arc_patch_shift calls, each on a random node
///                            along the end edge of a random one of its arcs (refused: critical nodes,
///                            one-edge arcs onto another node, ...);
/// BM_arc_patch_shift/tets:T  per iteration: 256 arc_patch_shift calls, each on a random arc across a
///                            random face around a random edge of its path (many are refused by their
///                            preconditions: boundary creases, a boundary arc across an interior face...).
/// Both run derefine() on the refinement vertices every 16 calls, timed with the calls. Counters:
/// ns_per_op (per applied operator, de-refinement included), applied (share of calls applied),
/// derefine_share (share of the time spent in derefine), splits_per_op and collapses_per_op, tets
/// (the model after the run: the operators random-walk the same model across iterations), failed (calls
/// that ended in refinement_failed, NODEARCPATCHSHIFT only). The share of
/// the split operations themselves is read off a callgrind profile of these cases (README).
/// The random draws come from a fixed seed per case, so the operator sequence is the same every run.
/// The *_fixed variants walk a fixed number of iterations from a fresh model, so two builds run the
/// same operator sequence (the plain ones walk as far as --benchmark_min_time allows).
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <random>
#include <vector>

#include "bench_clock.hpp"
#include "shift/shift.hpp"
#include "shift/wheel.hpp"
#include "synth/tmesh_gen.hpp"

namespace {

using namespace hexc;
using bench::now_seconds;

Model* cached_model(int which, std::uint32_t target_tets) {
    static std::map<std::pair<int, std::uint32_t>, std::unique_ptr<Model>> cache;
    auto& slot = cache[{which, target_tets}];
    if (!slot) {
        slot = synth::generate_tmesh({.blocks = 20, .target_tets = target_tets, .seed = 1}).model;
        slot->mesh.listener = &slot->emb;
    }
    return slot.get();
}

struct Run {
    std::uint64_t calls = 0, applied = 0;
    std::uint64_t failed = 0;  ///< refinement_failed (the embedding is then invalid; the walk goes on)
    double op_s = 0, derefine_s = 0;
    ShiftStats st;
    DirtyVerts dirty;
};

void report(benchmark::State& state, const Run& r, const Model& md) {
    const double applied = static_cast<double>(std::max<std::uint64_t>(1, r.applied));
    state.counters["ns_per_op"] = 1e9 * (r.op_s + r.derefine_s) / applied;
    state.counters["applied"] = static_cast<double>(r.applied) / static_cast<double>(std::max<std::uint64_t>(1, r.calls));
    state.counters["derefine_share"] = r.derefine_s / (r.op_s + r.derefine_s);
    state.counters["splits_per_op"] =
        static_cast<double>(r.st.tet_splits + r.st.face_splits + r.st.edge_splits) / applied;
    state.counters["collapses_per_op"] = static_cast<double>(r.st.collapses) / applied;
    state.counters["tets"] = md.mesh.n_tets();
    state.counters["failed"] = static_cast<double>(r.failed);
}

/// Times one operator call (`op` returns whether it applied), then de-refines every 16 calls.
template <class Op>
void timed_call(Run& r, TetMesh& m, Op&& op) {
    double t0 = now_seconds();
    r.applied += op();
    r.op_s += now_seconds() - t0;
    if (r.calls++ % 16 != 15) return;
    t0 = now_seconds();
    derefine(m, r.dirty, r.st);
    r.derefine_s += now_seconds() - t0;
}

/// `which` keys the cached model, so each registered variant walks its own.
void patch_shift_walk(benchmark::State& state, int which) {
    Model& md = *cached_model(which, static_cast<std::uint32_t>(state.range(0)));
    TetMesh& m = md.mesh;
    std::vector<Patch> interior;
    for (std::uint32_t p = 0; p < md.cx.n_patches(); ++p)
        if (!md.cx.is_boundary(Patch{p}) && !(md.cx.patch_flags[p] & flag_feature)) interior.push_back(Patch{p});
    std::mt19937_64 rng(11);
    std::vector<HalfFace> faces;
    Run r;
    for (auto _ : state) {
        for (int k = 0; k < 256; ++k) {
            const Patch p = interior[rng() % interior.size()];
            md.emb.patch_halffaces(m, p, faces);  // untimed: a random face needs the face list
            const HalfFace h = faces[rng() % faces.size()];
            const Tet c = (rng() & 1u) && m.opp(h).valid() ? tet_of(m.opp(h)) : tet_of(h);
            timed_call(r, m, [&] { return patch_shift(m, md.emb, p, c, r.st, r.dirty).ok(); });
        }
    }
    state.SetIterationTime(r.op_s + r.derefine_s);
    report(state, r, md);
}

void arc_patch_shift_walk(benchmark::State& state, int which) {
    Model& md = *cached_model(which, static_cast<std::uint32_t>(state.range(0)));
    TetMesh& m = md.mesh;
    std::mt19937_64 rng(12);
    std::vector<Edge> edges;
    std::vector<Vert> verts;
    shift_detail::Wheel wheel;
    Run r;
    for (auto _ : state) {
        for (int k = 0; k < 256; ++k) {
            const Arc a{static_cast<std::uint32_t>(rng() % md.cx.n_arcs())};
            md.emb.arc_path(m, a, edges, verts);  // untimed: the random face needs the arc's path
            wheel.load(m, edges[rng() % edges.size()]);
            const HalfFace f = wheel.any(static_cast<int>(rng() % static_cast<unsigned>(wheel.n_faces())));
            timed_call(r, m, [&] { return arc_patch_shift(m, md.emb, a, f, r.st, r.dirty).ok(); });
        }
    }
    state.SetIterationTime(r.op_s + r.derefine_s);
    report(state, r, md);
}

/// `cheapest_fan`: node_arc_patch_shift's fan order (false: the first fan found, the order before 2026-12-22).
void node_arc_patch_shift_walk(benchmark::State& state, int which, bool cheapest_fan = true) {
    Model& md = *cached_model(which, static_cast<std::uint32_t>(state.range(0)));
    TetMesh& m = md.mesh;
    std::mt19937_64 rng(13);
    Run r;
    for (auto _ : state) {
        for (int k = 0; k < 64; ++k) {
            const Node n{static_cast<std::uint32_t>(rng() % md.cx.n_nodes())};
            const auto& out = md.cx.node_halfarcs[n.v];
            const HalfArc h = out[rng() % out.size()];
            const Edge e = h.reversed() ? md.emb.arc_last(h.arc()) : md.emb.arc_first(h.arc());
            timed_call(r, m, [&] {
                const NodeArcPatchShiftResult res = node_arc_patch_shift(m, md.emb, n, e, r.st, r.dirty, {}, cheapest_fan);
                r.failed += res.why == ShiftRefusal::refinement_failed;
                return res.ok();
            });
        }
    }
    state.SetIterationTime(r.op_s + r.derefine_s);
    report(state, r, md);
}

void BM_patch_shift(benchmark::State& state) { patch_shift_walk(state, 0); }
void BM_arc_patch_shift(benchmark::State& state) { arc_patch_shift_walk(state, 1); }
void BM_node_arc_patch_shift(benchmark::State& state) { node_arc_patch_shift_walk(state, 2); }
/// The same walks over a fixed number of iterations (about a second each at 10^4-10^5 tets): the runs
/// above walk as far as --benchmark_min_time allows, so two builds end on different models and their
/// figures mix the change with the walk's length; these compare two builds on the same operator sequence.
void BM_patch_shift_fixed(benchmark::State& state) { patch_shift_walk(state, 3); }
void BM_arc_patch_shift_fixed(benchmark::State& state) { arc_patch_shift_walk(state, 4); }
void BM_node_arc_patch_shift_fixed(benchmark::State& state) { node_arc_patch_shift_walk(state, 5); }
/// The same walk with the fans taken in wheel order (how much the cheapest-fan order saves, one binary).
void BM_node_arc_patch_shift_first_fans_fixed(benchmark::State& state) { node_arc_patch_shift_walk(state, 6, false); }

}  // namespace

BENCHMARK(BM_node_arc_patch_shift)->ArgName("tets")->Arg(10000)->Arg(100000)->Arg(1000000)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_patch_shift)->ArgName("tets")->Arg(10000)->Arg(100000)->Arg(1000000)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_arc_patch_shift)->ArgName("tets")->Arg(10000)->Arg(100000)->Arg(1000000)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_node_arc_patch_shift_fixed)->ArgName("tets")->Arg(10000)->Arg(100000)->Iterations(40)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_node_arc_patch_shift_first_fans_fixed)->ArgName("tets")->Arg(10000)->Arg(100000)->Iterations(40)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_patch_shift_fixed)->ArgName("tets")->Arg(10000)->Arg(100000)->Iterations(1000)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_arc_patch_shift_fixed)->ArgName("tets")->Arg(10000)->Arg(100000)->Iterations(300)->UseManualTime()->Unit(benchmark::kMicrosecond);
