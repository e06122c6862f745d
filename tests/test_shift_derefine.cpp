// De-refinement's shortcuts (issue 4): the embedding's cell rules read once per vertex (move_rule /
// admits) and the session that does not retry a vertex nothing touched must not change a single
// decision. Each test runs the pruned path against one that cannot prune and compares the meshes.
#include <doctest/doctest.h>

#include <random>

#include "check/check_embedding.hpp"
#include "check/check_topology.hpp"
#include "embedded_grid.hpp"
#include "shift/shift.hpp"

using namespace hexc;
using fixtures::octants;
using fixtures::violations;

namespace {

/// Forwards everything to the embedding but is not one, so derefine cannot read its cell rules and
/// scores and tries every edge of a vertex (collapse_edge's veto still refuses what the rules refuse).
struct Forwarder final : MeshListener {
    Embedding* emb;
    explicit Forwarder(Embedding* e) : emb(e) {}
    void on_change(const TetMesh& m, const MeshDelta& d) override { emb->on_change(m, d); }
    void on_compact(const TetMesh& m, const Compaction& c) override { emb->on_compact(m, c); }
    bool allow_collapse(const TetMesh& m, Edge e, Vert from, Vert to) override { return emb->allow_collapse(m, e, from, to); }
    bool allow_flip(const TetMesh& m, std::span<const Tet> tets, Edge removed) override {
        return emb->allow_flip(m, tets, removed);
    }
};

/// Random NODEARCPATCHSHIFTs and ARCPATCHSHIFTs (fixed seed), de-refining with `derefine_every` calls in
/// between; the refinement vertices of the whole run go to `refined`.
void random_walk(Model& md, int ops, ShiftStats& st, DirtyVerts& dirty, std::vector<Vert>& refined, int derefine_every) {
    std::mt19937_64 rng(7);
    std::vector<Edge> edges;
    std::vector<Vert> verts;
    for (int i = 0; i < ops; ++i) {
        const std::size_t before = dirty.size();
        if (rng() % 2) {
            const Node n{static_cast<std::uint32_t>(rng() % md.cx.n_nodes())};
            const auto& out = md.cx.node_halfarcs[n.v];
            const HalfArc h = out[rng() % out.size()];
            const Edge e = h.reversed() ? md.emb.arc_last(h.arc()) : md.emb.arc_first(h.arc());
            (void)node_arc_patch_shift(md.mesh, md.emb, n, e, st, dirty);
        } else {
            const Arc a{static_cast<std::uint32_t>(rng() % md.cx.n_arcs())};
            md.emb.arc_path(md.mesh, a, edges, verts);
            const Edge e = edges[rng() % edges.size()];
            std::vector<RingTet> ring;
            md.mesh.edge_ring(e, ring);
            const RingTet& r = ring[rng() % ring.size()];
            (void)arc_patch_shift(md.mesh, md.emb, a, hf(r.t, r.lc), st, dirty);
        }
        for (std::size_t k = before; k < dirty.size(); ++k) refined.push_back(dirty.verts[k]);
        if (derefine_every > 0 && i % derefine_every == derefine_every - 1) derefine(md.mesh, dirty, st);
    }
}

/// The meshes are the same element for element (ids, corners, positions).
void require_same_mesh(const TetMesh& a, const TetMesh& b) {
    REQUIRE(a.n_tets() == b.n_tets());
    REQUIRE(a.n_verts() == b.n_verts());
    REQUIRE(a.tet_capacity() == b.tet_capacity());
    for (std::uint32_t t = 0; t < a.tet_capacity(); ++t) {
        REQUIRE(a.alive(Tet{t}) == b.alive(Tet{t}));
        if (!a.alive(Tet{t})) continue;
        for (int i = 0; i < 4; ++i) {
            REQUIRE(a.vert(Tet{t}, i) == b.vert(Tet{t}, i));
            REQUIRE(a.pos(a.vert(Tet{t}, i)) == b.pos(b.vert(Tet{t}, i)));
        }
    }
}

/// Two copies of the octants model walked the same way (random_walk with `ops`, `derefine_every`),
/// required equal: the two sides of a "decides the same" comparison.
struct TwinWalk {
    std::unique_ptr<Model> a = octants(2), b = octants(2);
    ShiftStats st_a, st_b;
    DirtyVerts dirty_a, dirty_b;
    std::vector<Vert> refined_a, refined_b;
    TwinWalk(int ops, int derefine_every) {
        random_walk(*a, ops, st_a, dirty_a, refined_a, derefine_every);
        random_walk(*b, ops, st_b, dirty_b, refined_b, derefine_every);
        require_same_mesh(a->mesh, b->mesh);
    }
};

}  // namespace

TEST_CASE("shift/derefine's move rule refuses only collapses the embedding vetoes") {
    auto md = octants(2);
    ShiftStats st;
    DirtyVerts dirty;
    std::vector<Vert> refined;
    random_walk(*md, 24, st, dirty, refined, 0);  // refinement vertices on arcs, patches and in blocks
    REQUIRE(violations(*md).empty());
    const TetMesh& m = md->mesh;
    std::array<int, 4> kinds{};
    int refused_by_rule = 0, allowed = 0;
    std::vector<Tet> star;
    for (std::uint32_t v = 0; v < m.vert_capacity(); ++v) {
        if (!m.alive(Vert{v})) continue;
        m.vert_star(Vert{v}, star);
        const Embedding::MoveRule rule = md->emb.move_rule(Vert{v});
        ++kinds[rule.kind];
        for (const Tet t : star)
            for (int c = 0; c < 4; ++c) {
                const int lv = m.local_vert(t, Vert{v});
                if (c == lv) continue;
                const Edge e = m.edge(t, local::edge_of[lv][c]);
                const Vert to = m.edge_v(e, 0) == Vert{v} ? m.edge_v(e, 1) : m.edge_v(e, 0);
                const bool ok = md->emb.allow_collapse(m, e, Vert{v}, to);
                allowed += ok;
                if (md->emb.admits(rule, e)) continue;
                ++refused_by_rule;
                CAPTURE(v);
                CAPTURE(e.v);
                REQUIRE_FALSE(ok);
            }
    }
    MESSAGE("rules: nowhere ", kinds[0], ", along an arc ", kinds[1], ", in a patch ", kinds[2], ", anywhere ", kinds[3],
            "; (vertex, edge) pairs refused by the rule ", refused_by_rule, ", allowed ", allowed);
    for (const int k : kinds) CHECK(k > 0);
    CHECK(refused_by_rule > 0);
    CHECK(allowed > 0);
}

TEST_CASE("shift/derefine decides the same with and without the embedding's cell rules") {
    auto pruned = octants(2), full = octants(2);
    Forwarder fwd(&full->emb);
    full->mesh.listener = &fwd;
    ShiftStats st_p, st_f;
    DirtyVerts dirty_p, dirty_f;
    std::vector<Vert> refined_p, refined_f;
    random_walk(*pruned, 40, st_p, dirty_p, refined_p, 4);
    random_walk(*full, 40, st_f, dirty_f, refined_f, 4);
    MESSAGE("splits ", st_p.edge_splits + st_p.face_splits + st_p.tet_splits, ", collapses ", st_p.collapses, ", tets ",
            pruned->mesh.n_tets());
    CHECK(st_p.collapses > 0);
    CHECK(st_p.collapses == st_f.collapses);
    require_same_mesh(pruned->mesh, full->mesh);
    CHECK(violations(*pruned).empty());
}

TEST_CASE("shift/derefine_listed decides the same as repeated derefine calls") {
    // derefine_listed keeps one session over its passes (a pinned vertex no collapse touched is not
    // retried); fresh derefine calls retry every vertex once per call
    TwinWalk w(40, 0);
    Model *listed = w.a.get(), *calls = w.b.get();
    ShiftStats &st_l = w.st_a, &st_c = w.st_b;
    std::vector<Vert> &refined_l = w.refined_a, &refined_c = w.refined_b;
    const std::uint64_t before = st_l.collapses, skips_before = st_l.derefine_skips;
    derefine_listed(listed->mesh, refined_l, st_l, 4);
    std::sort(refined_c.begin(), refined_c.end());
    refined_c.erase(std::unique(refined_c.begin(), refined_c.end()), refined_c.end());
    for (int pass = 0; pass < 4; ++pass) {
        const std::uint64_t pass_before = st_c.collapses;
        DirtyVerts all;
        for (auto it = refined_c.rbegin(); it != refined_c.rend(); ++it)
            if (calls->mesh.alive(*it)) all.push_back(*it);
        derefine(calls->mesh, all, st_c);
        if (st_c.collapses == pass_before) break;
    }
    MESSAGE("refinement vertices ", refined_l.size(), ", removed by the final passes ", st_l.collapses - before,
            ", retries left out ", st_l.derefine_skips - skips_before, " (one derefine per pass: ",
            st_c.derefine_skips - skips_before, ")");
    CHECK(st_l.collapses > before);
    CHECK(st_l.derefine_skips > st_c.derefine_skips);  // the session carries over the passes
    CHECK(st_l.collapses == st_c.collapses);
    require_same_mesh(listed->mesh, calls->mesh);
    CHECK(violations(*listed).empty());
}

TEST_CASE("shift/derefine_all sees every refinement vertex the dirty list retired") {
    // a walk de-refining every 2 operators: vertices still needed after kMaxDerefineTries calls leave the
    // list; derefine_all must decide as derefine_listed over every vertex the walk ever pushed
    TwinWalk w(80, 2);
    Model *all = w.a.get(), *listed = w.b.get();
    ShiftStats &st_a = w.st_a, &st_l = w.st_b;
    DirtyVerts &dirty_a = w.dirty_a, &dirty_l = w.dirty_b;
    REQUIRE_FALSE(dirty_a.retired.empty());
    const std::uint64_t before = st_a.collapses, on_list = dirty_a.size();
    derefine_all(all->mesh, dirty_a, st_a, 4);
    derefine_listed(listed->mesh, w.refined_b, st_l, 4);
    MESSAGE("retired ", dirty_l.retired.size(), ", on the list ", dirty_l.size(), ", removed at the end ",
            st_a.collapses - before);
    CHECK(st_a.collapses - before > on_list);  // some of the removed ones had been retired (28, 1, 8)
    CHECK(st_a.collapses == st_l.collapses);
    require_same_mesh(all->mesh, listed->mesh);
    CHECK(dirty_a.empty());
    CHECK(dirty_a.retired.empty());
    CHECK(violations(*all).empty());
}
