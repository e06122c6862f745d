// Shift operators (Sec. 5.1-5.2): base operators toggle what the paper says; patch_shift keeps the
// embedding valid, refining (rule IV) exactly when the apex is not free; de-refinement undoes refinement.
#include <doctest/doctest.h>

#include <random>

#include "check/check_embedding.hpp"
#include "check/check_topology.hpp"
#include "embedded_grid.hpp"
#include "shift/shift.hpp"

using namespace hexc;
using fixtures::grid_model;
using fixtures::GridSpec;
using fixtures::violations;

namespace {

/// Two blocks side by side (x < 2 and x > 2), s fine cubes per coarse cell; the wall x = 2 is one patch.
std::unique_ptr<Model> two_blocks(int s = 2) {
    GridSpec g;
    g.gx = 2;
    g.s = s;
    g.block_of_cell = [](int i, int, int) { return static_cast<std::uint32_t>(i); };
    auto md = grid_model(g);
    md->mesh.listener = &md->emb;
    return md;
}

Patch wall(const Model& md) {
    for (std::uint32_t p = 0; p < md.cx.n_patches(); ++p)
        if (!md.cx.is_boundary(Patch{p})) return Patch{p};
    return Patch{};
}

std::uint32_t tets_in(const Model& md, Block b) {
    std::vector<Tet> t;
    md.emb.block_tets(md.mesh, b, t);
    return static_cast<std::uint32_t>(t.size());
}

/// A tet of block `b` with a face in patch p whose apex satisfies `want_free`.
Tet tet_on_wall(const Model& md, Patch p, Block b, bool want_free) {
    for (std::uint32_t t = 0; t < md.mesh.n_tets(); ++t) {
        if (md.emb.block_of(Tet{t}) != b) continue;
        for (int lf = 0; lf < 4; ++lf) {
            if (md.emb.patch_of(hf(Tet{t}, lf)) != p) continue;
            const Vert x = md.mesh.vert(Tet{t}, lf);
            const bool free = md.emb.patch_faces_at(x) == 0 && md.emb.arc_edges_at(x) == 0;
            if (free == want_free) return Tet{t};
        }
    }
    return Tet{};
}

}  // namespace

TEST_CASE("shift/patch_shift across a tet with a free apex: no refinement, the tet changes block") {
    auto md = two_blocks();
    const Patch p = wall(*md);
    const Tet c = tet_on_wall(*md, p, Block{0}, true);
    REQUIRE(c.valid());
    const std::uint32_t b0 = tets_in(*md, Block{0}), b1 = tets_in(*md, Block{1});
    std::vector<HalfFace> faces;
    md->emb.patch_halffaces(md->mesh, p, faces);
    const std::size_t f0 = faces.size();
    ShiftStats st;
    DirtyVerts dirty;
    const PatchShiftResult r = patch_shift(md->mesh, md->emb, p, c, st, dirty);
    REQUIRE(r.ok());
    CHECK_FALSE(r.refined);
    CHECK(md->emb.block_of(c) == Block{1});
    CHECK(tets_in(*md, Block{0}) == b0 - 1);
    CHECK(tets_in(*md, Block{1}) == b1 + 1);
    md->emb.patch_halffaces(md->mesh, p, faces);
    CHECK(faces.size() == f0 + 2);  // F out, the two other faces through the apex in
    CHECK(violations(*md).empty());
    // and back: c now sees p from the other side
    REQUIRE(patch_shift(md->mesh, md->emb, p, c, st, dirty).ok());
    CHECK(md->emb.block_of(c) == Block{0});
    md->emb.patch_halffaces(md->mesh, p, faces);
    CHECK(faces.size() == f0);
    CHECK(violations(*md).empty());
    CHECK(st.patch_shifts == 2);
    CHECK(st.tet_splits == 0);
}

TEST_CASE("shift/rule IV: an apex on another cell is refined away first") {
    auto md = two_blocks(1);  // s = 1: every vertex is on the boundary or the wall
    const Patch p = wall(*md);
    const Tet c = tet_on_wall(*md, p, Block{0}, false);
    REQUIRE(c.valid());
    // without refinement the base operator would let p touch another cell at the apex
    {
        auto probe = two_blocks(1);
        ShiftStats st;
        if (patch_shift_base(probe->mesh, probe->emb, p, c, st) == ShiftRefusal::none)
            CHECK_FALSE(violations(*probe).empty());
        else
            CHECK(patch_shift_base(probe->mesh, probe->emb, p, c, st) == ShiftRefusal::overlap);
    }
    ShiftStats st;
    DirtyVerts dirty;
    const PatchShiftResult r = patch_shift(md->mesh, md->emb, p, c, st, dirty);
    REQUIRE(r.ok());
    CHECK(r.refined);
    CHECK(st.tet_splits == 1);
    CHECK(st.by_rule[3] == 1);
    CHECK(dirty.size() == 1);
    CHECK(md->emb.block_of(r.shifted) == Block{1});
    CHECK(violations(*md).empty());
    // the refinement vertex is now inside p; de-refinement may move it within p only
    derefine(md->mesh, dirty, st);
    CHECK(violations(*md).empty());
}

TEST_CASE("shift/refusals") {
    auto md = two_blocks();
    ShiftStats st;
    DirtyVerts dirty;
    const Patch p = wall(*md);
    Patch boundary;
    for (std::uint32_t q = 0; q < md->cx.n_patches(); ++q)
        if (md->cx.is_boundary(Patch{q})) boundary = Patch{q};
    const Tet c = tet_on_wall(*md, p, Block{0}, true);
    CHECK(patch_shift(md->mesh, md->emb, boundary, c, st, dirty).why == ShiftRefusal::boundary_cell);
    CHECK(patch_shift(md->mesh, md->emb, Patch{999}, c, st, dirty).why == ShiftRefusal::bad_id);
    Tet far;
    for (std::uint32_t t = 0; t < md->mesh.n_tets() && !far.valid(); ++t) {
        bool touches = false;
        for (int lf = 0; lf < 4; ++lf) touches |= md->emb.patch_of(hf(Tet{t}, lf)) == p;
        if (!touches) far = Tet{t};
    }
    CHECK(patch_shift(md->mesh, md->emb, p, far, st, dirty).why == ShiftRefusal::not_incident);
    md->cx.patch_flags[p.v] |= flag_feature;
    CHECK(patch_shift(md->mesh, md->emb, p, c, st, dirty).why == ShiftRefusal::fixed_cell);
    CHECK(st.patch_shifts == 0);
    CHECK(violations(*md).empty());
}

TEST_CASE("shift/base node_shift and arc_shift toggle exactly, and alone break the embedding") {
    auto md = two_blocks();
    ShiftStats st;
    const Node n{0};
    const Vert v = md->emb.node_vert(n);
    const Edge e = md->emb.arc_first(md->cx.node_halfarcs[0][0].arc());
    const Arc a = md->emb.arc_of(e);
    REQUIRE(a.valid());
    REQUIRE((md->mesh.edge_v(e, 0) == v || md->mesh.edge_v(e, 1) == v));
    REQUIRE(node_shift_base(md->mesh, md->emb, n, e, st) == ShiftRefusal::none);
    CHECK(md->emb.node_vert(n) != v);
    CHECK_FALSE(md->emb.arc_of(e).valid());
    CHECK_FALSE(md->emb.node_of(v).valid());
    CHECK_FALSE(violations(*md).empty());  // the other arcs at v are disconnected: Sec. 5.1 says so

    auto m2 = two_blocks();
    // a face of a patch at an arc edge: its other two edges join the arc, the arc edge leaves it
    const Arc a2{0};
    const Edge e2 = m2->emb.arc_first(a2);
    std::vector<RingTet> ring;
    m2->mesh.edge_ring(e2, ring);
    const HalfFace f = hf(ring[0].t, ring[0].lc);
    std::vector<std::uint32_t> before;
    for (const auto k : local::face_edge[lf_of(f)]) before.push_back(m2->emb.arc_of(m2->mesh.edge(tet_of(f), k)).v);
    REQUIRE(arc_shift_base(m2->mesh, m2->emb, a2, f, st) == ShiftRefusal::none);
    int i = 0;
    for (const auto k : local::face_edge[lf_of(f)]) {
        const Arc now = m2->emb.arc_of(m2->mesh.edge(tet_of(f), k));
        CHECK((before[i] == a2.v) != (now == a2));
        ++i;
    }
    CHECK_FALSE(m2->emb.patch_of(f).valid());
    CHECK(st.node_shifts == 1);
    CHECK(st.arc_shifts == 1);
}

TEST_CASE("shift/random patch shifts with de-refinement keep the embedding valid and the mesh bounded") {
    auto md = two_blocks();
    const Patch p = wall(*md);
    const std::uint32_t t0 = md->mesh.n_tets();
    std::mt19937_64 rng(3);
    ShiftStats st;
    DirtyVerts dirty;
    std::vector<HalfFace> faces;
    std::uint32_t max_tets = t0;
    for (int i = 0; i < 300; ++i) {
        md->emb.patch_halffaces(md->mesh, p, faces);
        const HalfFace h = faces[rng() % faces.size()];
        const Tet c = rng() % 2 ? tet_of(h) : tet_of(md->mesh.opp(h));
        const PatchShiftResult r = patch_shift(md->mesh, md->emb, p, c, st, dirty);
        REQUIRE_MESSAGE(r.ok(), "op ", i, ": ", to_string(r.why));
        const std::string v = violations(*md);
        REQUIRE_MESSAGE(v.empty(), "op ", i, ": ", v);
        if (i % 10 == 9) {
            derefine(md->mesh, dirty, st);
            const std::string w = violations(*md);
            REQUIRE_MESSAGE(w.empty(), "derefine after op ", i, ": ", w);
        }
        max_tets = std::max(max_tets, md->mesh.n_tets());
    }
    MESSAGE(st.patch_shifts, " shifts, ", st.tet_splits, " splits, ", st.collapses, " collapses; tets ", t0, " -> max ",
            max_tets, ", end ", md->mesh.n_tets(), ", dirty left ", dirty.size());
    CHECK(st.tet_splits > 0);
    CHECK(st.collapses > 0);
    CHECK(md->mesh.n_tets() < 2 * t0);
}

TEST_CASE("shift/a tet moved into a block with another chart is re-expressed in that chart") {
    auto md = two_blocks();
    for (std::uint32_t t = 0; t < md->mesh.n_tets(); ++t)
        if (md->emb.block_of(Tet{t}) == Block{1})
            for (int i = 0; i < 4; ++i) md->mesh.tet_uvw[4 * t + i] += Vec3(5, 0, 0);  // block 1: a shifted chart
    const Patch p = wall(*md);
    const Tet c = tet_on_wall(*md, p, Block{0}, true);
    std::array<Vec3, 4> before;
    for (int i = 0; i < 4; ++i) before[i] = md->mesh.tet_uvw[4 * c.v + i];
    ShiftStats st;
    DirtyVerts dirty;
    REQUIRE(patch_shift(md->mesh, md->emb, p, c, st, dirty).ok());
    REQUIRE(md->emb.block_of(c) == Block{1});
    for (int i = 0; i < 4; ++i) CHECK(md->mesh.tet_uvw[4 * c.v + i] == before[i] + Vec3(5, 0, 0));
    // every face of c inside block 1 now agrees with the neighbour's chart
    for (int lf = 0; lf < 4; ++lf) {
        const HalfFace o = md->mesh.opp(hf(c, lf));
        if (!o.valid() || md->emb.block_of(tet_of(o)) != Block{1}) continue;
        for (int i = 0; i < 4; ++i) {
            if (i == lf) continue;
            const Tet n = tet_of(o);
            CHECK(md->mesh.tet_uvw[4 * c.v + i] == md->mesh.tet_uvw[4 * n.v + md->mesh.local_vert(n, md->mesh.vert(c, i))]);
        }
    }
    REQUIRE(patch_shift(md->mesh, md->emb, p, c, st, dirty).ok());  // and back into block 0's chart
    for (int i = 0; i < 4; ++i) CHECK(md->mesh.tet_uvw[4 * c.v + i] == before[i]);
}
