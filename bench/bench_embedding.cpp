/// What keeping the embedding in sync costs: refine/de-refine on a generated T-mesh with the embedding as
/// the mesh's listener (embedded:1: inverse maps, counters, anchors, collapse veto) or without (embedded:0).
///
/// BM_embedded_cycle/tets:T/embedded:E — per iteration, on a generate_tmesh model of 20 blocks:
///   patch phase: patch faces split 1:3 at their centroids (split_face: patch counters, halfpatch tags) —
///                every face whose tets no earlier split of the pass touched — then each new vertex
///                collapsed back onto the face's first corner (the veto checks it stays inside its patch);
///   block phase: every tet split 1:4 at its barycentre, then every inserted vertex collapsed back onto
///                its parent's corner 0 (the exact inverse, so every iteration starts from the same mesh).
/// Counters: ns per operation of each phase. The patch-face list is rebuilt untimed each iteration (ids
/// move through a cycle). check_topology + check_embedding run once at the end, untimed.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <vector>

#include "bench_clock.hpp"
#include "check/check_embedding.hpp"
#include "check/check_topology.hpp"
#include "core/str.hpp"
#include "mesh/ops.hpp"
#include "synth/tmesh_gen.hpp"

namespace {

using namespace hexc;
using bench::now_seconds;

/// One model per (size, embedded): a run without the listener leaves the embedding stale by design.
Model* cached_model(std::uint32_t target_tets, bool embedded) {
    static std::map<std::pair<std::uint32_t, bool>, std::unique_ptr<Model>> cache;
    auto& slot = cache[{target_tets, embedded}];
    if (!slot) slot = synth::generate_tmesh({.blocks = 20, .target_tets = target_tets, .seed = 1}).model;
    return slot.get();
}

/// One side-0 half-face of every patch face.
std::vector<HalfFace> patch_faces(const Model& md) {
    std::vector<HalfFace> out;
    for (std::uint32_t h = 0; h < 4 * md.mesh.tet_capacity(); ++h) {
        const HalfPatch hp = md.emb.halfpatch_of(HalfFace{h});
        if (md.mesh.alive(tet_of(HalfFace{h})) && hp.valid() && hp.side() == 0) out.push_back(HalfFace{h});
    }
    return out;
}

void BM_embedded_cycle(benchmark::State& state) {
    const bool embedded = state.range(1) != 0;
    Model& md = *cached_model(static_cast<std::uint32_t>(state.range(0)), embedded);
    TetMesh& m = md.mesh;
    m.listener = embedded ? &md.emb : nullptr;
    const Eigen::Vector3d third = Eigen::Vector3d::Constant(1.0 / 3.0);
    const Eigen::Vector4d quarter = Eigen::Vector4d::Constant(0.25);
    double patch_s = 0, block_s = 0;
    std::uint64_t patch_ops = 0, block_ops = 0, refused_split = 0, refused_undo = 0, refused_remove = 0;
    std::vector<std::pair<Vert, Vert>> undo;
    std::vector<char> touched;
    std::vector<Tet> parents;
    for (auto _ : state) {
        state.PauseTiming();
        const std::vector<HalfFace> faces = patch_faces(md);
        state.ResumeTiming();
        // Only faces whose two tets no earlier split of this pass touched: a split rewrites its parents'
        // rows, so a later face id of the same tet would name a face at the new vertex.
        touched.assign(m.tet_capacity(), 0);
        double t0 = now_seconds();
        undo.clear();
        for (const HalfFace h : faces) {
            const HalfFace o = m.opp(h);
            touched.resize(m.tet_capacity(), 0);  // the opposite tet may be a child of an earlier split
            if (touched[tet_of(h).v] || (o.valid() && touched[tet_of(o).v])) continue;
            touched[tet_of(h).v] = 1;
            if (o.valid()) touched[tet_of(o).v] = 1;
            const Vert corner = m.hf_verts(h)[0];
            const SplitFaceResult r = split_face(m, h, third);
            if (r.ok()) {
                undo.emplace_back(r.v, corner);
                touched.resize(m.tet_capacity(), 0);
                for (int i = 0; i < r.n_tets; ++i) touched[r.tets[i].v] = 1;  // its children too
            }
            refused_split += !r.ok();
        }
        for (const auto& [v, corner] : undo) {
            const Refusal why = collapse_edge(m, m.find_edge(v, corner), v).why;
            if (why != Refusal::none && std::getenv("HEXC_BENCH_DEBUG")) std::fprintf(stderr, "undo refused: %s\n", to_string(why));
            refused_undo += why != Refusal::none;
        }
        patch_s += now_seconds() - t0;
        patch_ops += 2 * undo.size();
        t0 = now_seconds();
        parents.clear();  // before splitting: children may reuse freed ids below the capacity
        for (std::uint32_t t = 0; t < m.tet_capacity(); ++t)
            if (m.alive(Tet{t})) parents.push_back(Tet{t});
        undo.clear();
        for (const Tet t : parents) {
            const Vert corner = m.vert(t, 0);
            const SplitTetResult r = split_tet(m, t, quarter);
            if (r.ok()) undo.emplace_back(r.v, corner);
        }
        // undo exactly (collapse onto the parent's corner 0), so every iteration starts from the same mesh
        for (const auto& [v, corner] : undo) refused_remove += !collapse_edge(m, m.find_edge(v, corner), v).ok();
        block_s += now_seconds() - t0;
        block_ops += 2 * undo.size();
    }
    m.listener = nullptr;
    const auto tv = check_topology(m);
    const auto ev = embedded ? check_embedding(m, md.emb) : std::vector<Violation>{};
    const std::uint64_t refused = refused_split + refused_undo + refused_remove;
    if (!tv.empty() || !ev.empty() || refused != 0) {
        static std::string msg;  // SkipWithError keeps the pointer
        msg = str("the cycle did not restore a valid embedded mesh: refused ", refused_split, " splits, ", refused_undo,
                  " undos, ", refused_remove, " removals; ", first_violation(tv.empty() ? ev : tv));
        state.SkipWithError(msg.c_str());
        return;
    }
    state.counters["tets"] = m.n_tets();
    state.counters["ns_per_patch_op"] = 1e9 * patch_s / static_cast<double>(patch_ops);
    state.counters["ns_per_block_op"] = 1e9 * block_s / static_cast<double>(block_ops);
}

}  // namespace

BENCHMARK(BM_embedded_cycle)
    ->ArgNames({"tets", "embedded"})
    ->ArgsProduct({{10000, 100000}, {0, 1}})
    ->Unit(benchmark::kMillisecond);
