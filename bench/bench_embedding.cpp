/// What keeping the embedding in sync costs: refine/de-refine on a generated T-mesh with the embedding as
/// the mesh's listener (embedded:1: inverse maps, counters, anchors, collapse veto) or without (embedded:0).
///
/// BM_embedded_cycle/tets:T/embedded:E — per iteration, on a generate_tmesh model of 20 blocks:
///   patch phase: every patch face split 1:3 at its centroid (split_face: patch counters, halfpatch tags),
///                then each new vertex collapsed back onto the face's first corner (the veto checks it
///                stays inside its patch);
///   block phase: every tet split 1:4 at its barycentre, then every inserted vertex removed (remove_vertex).
/// Counters: ns per operation of each phase. The patch-face list is rebuilt untimed each iteration (ids
/// move through a cycle). check_topology + check_embedding run once at the end, untimed.
#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <vector>

#include "bench_clock.hpp"
#include "check/check_embedding.hpp"
#include "check/check_topology.hpp"
#include "mesh/ops.hpp"
#include "synth/tmesh_gen.hpp"

namespace {

using namespace hexc;
using bench::now_seconds;

Model* cached_model(std::uint32_t target_tets) {
    static std::map<std::uint32_t, std::unique_ptr<Model>> cache;
    auto& slot = cache[target_tets];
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
    Model& md = *cached_model(static_cast<std::uint32_t>(state.range(0)));
    TetMesh& m = md.mesh;
    const bool embedded = state.range(1) != 0;
    m.listener = embedded ? &md.emb : nullptr;
    const Eigen::Vector3d third = Eigen::Vector3d::Constant(1.0 / 3.0);
    const Eigen::Vector4d quarter = Eigen::Vector4d::Constant(0.25);
    double patch_s = 0, block_s = 0;
    std::uint64_t patch_ops = 0, block_ops = 0, refused = 0;
    std::vector<std::pair<Vert, Vert>> undo;
    std::vector<Vert> inserted;
    for (auto _ : state) {
        state.PauseTiming();
        const std::vector<HalfFace> faces = patch_faces(md);
        state.ResumeTiming();
        double t0 = now_seconds();
        undo.clear();
        for (const HalfFace h : faces) {
            const Vert corner = m.hf_verts(h)[0];
            const SplitFaceResult r = split_face(m, h, third);
            if (r.ok()) undo.emplace_back(r.v, corner);
            refused += !r.ok();
        }
        for (const auto& [v, corner] : undo) refused += !collapse_edge(m, m.find_edge(v, corner), v).ok();
        patch_s += now_seconds() - t0;
        patch_ops += faces.size() + undo.size();
        t0 = now_seconds();
        const std::uint32_t cap = m.tet_capacity();
        inserted.clear();
        for (std::uint32_t t = 0; t < cap; ++t) {
            if (!m.alive(Tet{t})) continue;
            const SplitTetResult r = split_tet(m, Tet{t}, quarter);
            if (r.ok()) inserted.push_back(r.v);
        }
        for (const Vert v : inserted) refused += !remove_vertex(m, v).ok();
        block_s += now_seconds() - t0;
        block_ops += 2 * inserted.size();
    }
    m.listener = nullptr;
    const auto tv = check_topology(m);
    const auto ev = check_embedding(m, md.emb);
    if (!tv.empty() || !ev.empty() || refused != 0) {
        state.SkipWithError("the cycle did not restore a valid embedded mesh");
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
