// The embedding updates of the arc and pillow-patch collapses (paper Sec. 5.3) on hand-made Kuhn-grid
// configurations: the embedding half (collapse::embed_arc_collapse, collapse_pillow_patch_embedding), then
// the connectivity half (engine/collapse, Sec. 4.1), then check_embedding on the complex it leaves.
#include <doctest/doctest.h>

#include <algorithm>
#include <functional>
#include <random>
#include <vector>

#include "collapse/connectivity.hpp"
#include "collapse/embedded.hpp"
#include "core/predicates.hpp"
#include "core/str.hpp"
#include "embedded_grid.hpp"
#include "fixtures.hpp"
#include "shift/collapse_embedding.hpp"
#include "shift/shift.hpp"
#include "shift/wheel.hpp"

using namespace hexc;
using fixtures::grid_model;
using fixtures::GridSpec;
using fixtures::violations;

namespace {

/// gx x gy x gz coarse cells of s^3 cubes, one block each: interior nodes where 6 arcs meet.
std::unique_ptr<Model> cells(int gx, int gy, int gz, int s) {
    GridSpec g;
    g.gx = gx, g.gy = gy, g.gz = gz, g.s = s;
    g.block_of_cell = [gx, gy](int i, int j, int k) { return static_cast<std::uint32_t>(i + gx * (j + gy * k)); };
    auto md = grid_model(g);
    md->mesh.listener = &md->emb;
    return md;
}

Node node_at(const Model& md, double x, double y, double z) {
    for (std::uint32_t n = 0; n < md.cx.n_nodes(); ++n)
        if (md.cx.alive(Node{n}) && md.emb.node_vert(Node{n}).valid() && md.mesh.pos(md.emb.node_vert(Node{n})) == Vec3(x, y, z))
            return Node{n};
    return {};
}

/// The halfarc from node a to node b, or invalid.
HalfArc halfarc_between(const Model& md, Node a, Node b) {
    for (const HalfArc h : md.cx.node_halfarcs[a.v])
        if (md.cx.halfarc_to(h) == b) return h;
    return {};
}

/// After a collapse (both halves): valid, and valid again after de-refinement.
void check_valid_then_derefine(Model& md, ShiftStats& st, DirtyVerts& dirty) {
    std::string v = violations(md);
    CHECK_MESSAGE(v.empty(), v);
    derefine(md.mesh, dirty, st);
    v = violations(md);
    CHECK_MESSAGE(v.empty(), v);
}

/// The embedding half of an arc collapse (collapse::embed_arc_collapse, no last successor; node merges
/// only with `merge`, so the other tests exercise NODEARCPATCHSHIFT), its postconditions, then the
/// connectivity half and the check.
void collapse_arc_and_check(Model& md, HalfArc h, ShiftStats& st, DirtyVerts& dirty, bool merge = false) {
    const Node from = md.cx.halfarc_from(h), to = md.cx.halfarc_to(h);
    REQUIRE(collapse::can_collapse_arc(md.cx, h).empty());
    const std::uint64_t steps0 = st.node_arc_patch_shifts + st.node_merges + st.arc_merges;
    std::vector<Edge> edges;
    std::vector<Vert> verts;
    REQUIRE(md.emb.arc_path(md.mesh, h.arc(), edges, verts));
    const std::string why = collapse::embed_arc_collapse(md.mesh, md.emb, h, Arc{}, st, dirty, nullptr, {.node_merge = merge});
    REQUIRE_MESSAGE(why.empty(), why);
    CHECK(st.node_arc_patch_shifts + st.node_merges + st.arc_merges - steps0 == edges.size());
    CHECK_FALSE(md.emb.node_vert(from).valid());
    const Vert target = md.emb.node_vert(to);
    for (std::uint32_t e = 0; e < md.mesh.edge_capacity(); ++e)
        if (md.mesh.alive(Edge{e})) REQUIRE(md.emb.arc_of(Edge{e}) != h.arc());
    for (std::uint32_t v = 0; v < md.mesh.vert_capacity(); ++v)
        if (md.mesh.alive(Vert{v})) REQUIRE(md.emb.node_of(Vert{v}) != from);
    // every other arc of n_from now ends at n_to's vertex, anchored there
    for (const HalfArc x : md.cx.node_halfarcs[from.v]) {
        if (x.arc() == h.arc()) continue;
        const Edge end = x.reversed() ? md.emb.arc_last(x.arc()) : md.emb.arc_first(x.arc());
        REQUIRE(end.valid());
        CHECK(md.emb.arc_of(end) == x.arc());
        CHECK((md.mesh.edge_v(end, 0) == target || md.mesh.edge_v(end, 1) == target));
    }
    collapse::collapse_arc_connectivity(md.cx, h);
    check_valid_then_derefine(md, st, dirty);
}

}  // namespace

TEST_CASE("collapse_arc_embedding/three edges from the centre of 8 blocks onto a boundary node") {
    auto md = cells(2, 2, 2, 3);
    const Node centre = node_at(*md, 3, 3, 3), top = node_at(*md, 3, 3, 6);
    REQUIRE(centre.valid());
    REQUIRE(top.valid());
    const HalfArc h = halfarc_between(*md, centre, top);
    REQUIRE(h.valid());
    ShiftStats st;
    DirtyVerts dirty;
    const std::size_t arcs_at_top = md->cx.node_halfarcs[top.v].size();
    collapse_arc_and_check(*md, h, st, dirty);
    // n_to had 5 arcs; the centre's 5 others join them
    CHECK(md->cx.node_halfarcs[node_at(*md, 3, 3, 6).v].size() == arcs_at_top - 1 + 5);
    MESSAGE("splits e/f/t ", st.edge_splits, "/", st.face_splits, "/", st.tet_splits, ", node shifts ", st.node_shifts,
            ", tets ", md->mesh.n_tets());
}

TEST_CASE("collapse_arc_embedding/between two interior nodes with 6 arcs each") {
    auto md = cells(3, 2, 2, 2);
    const Node a = node_at(*md, 2, 2, 2), b = node_at(*md, 4, 2, 2);
    REQUIRE(a.valid());
    REQUIRE(b.valid());
    REQUIRE(md->cx.node_halfarcs[a.v].size() == 6);
    REQUIRE(md->cx.node_halfarcs[b.v].size() == 6);
    const HalfArc h = halfarc_between(*md, a, b);
    REQUIRE(h.valid());
    ShiftStats st;
    DirtyVerts dirty;
    collapse_arc_and_check(*md, h, st, dirty);
    CHECK(md->cx.node_halfarcs[node_at(*md, 4, 2, 2).v].size() == 10);
}

TEST_CASE("collapse_arc_embedding/refusals before any change") {
    auto md = cells(2, 2, 2, 3);
    const Node centre = node_at(*md, 3, 3, 3), top = node_at(*md, 3, 3, 6);
    const HalfArc down = halfarc_between(*md, top, centre), up = halfarc_between(*md, centre, top);
    ShiftStats st;
    DirtyVerts dirty;
    const std::uint32_t tets = md->mesh.n_tets();
    auto refusal = [&](HalfArc h) { return collapse::embed_arc_collapse(md->mesh, md->emb, h, Arc{}, st, dirty, nullptr, {.node_merge = false}); };
    // A.1: the boundary node never moves inward
    CHECK(refusal(down).find("boundary_cell") != std::string::npos);
    md->cx.node_flags[centre.v] |= flag_critical;
    CHECK(refusal(up).find("fixed_cell") != std::string::npos);
    md->cx.node_flags[centre.v] &= static_cast<std::uint8_t>(~flag_critical);
    // a singular arc at the moving node must not be dragged
    const Arc other = md->cx.node_halfarcs[centre.v][0].arc() == up.arc() ? md->cx.node_halfarcs[centre.v][1].arc()
                                                                         : md->cx.node_halfarcs[centre.v][0].arc();
    md->cx.arc_flags[other.v] |= flag_singular;
    CHECK(refusal(up).find("fixed_cell") != std::string::npos);
    md->cx.arc_flags[other.v] &= static_cast<std::uint8_t>(~flag_singular);
    CHECK(md->mesh.n_tets() == tets);
    CHECK(st.node_shifts == 0);
    CHECK(violations(*md).empty());
}

TEST_CASE("collapse_arc_embedding/the connectivity update alone leaves the embedding invalid (the check has teeth)") {
    auto md = cells(2, 2, 2, 2);
    const HalfArc h = halfarc_between(*md, node_at(*md, 2, 2, 2), node_at(*md, 2, 2, 4));
    REQUIRE(h.valid());
    collapse::collapse_arc_connectivity(md->cx, h);
    CHECK_FALSE(violations(*md).empty());
}

namespace {

/// 3 x 3 x 3 coarse cells; the central column's two lower cells are blocks 1 (bottom) and 2 above it, the
/// rest is block 0. Each side of the column is labelled so that its x = 1 and y = 1 faces form one patch
/// A_k per layer k and its x = 2 and y = 2 faces one patch B_k: the vertical column edges at (1,1) and
/// (2,2) are then no arcs, and the wall p between blocks 1 and 2 is a pillow patch, bounded by an arc
/// via the corner (1,1) (patches p, A_0, A_1) and one via (2,2) (p, B_0, B_1) between the nodes at (2,1)
/// and (1,2). Coordinates below are fine (s = 2).
std::unique_ptr<Model> pillow_column(int s = 2) {
    GridSpec g;
    g.gx = g.gy = g.gz = 3;
    g.s = s;
    g.block_of_cell = [](int i, int j, int k) -> std::uint32_t {
        if (i == 1 && j == 1 && k <= 1) return 1 + static_cast<std::uint32_t>(k);
        return 0;
    };
    g.patch_label = [](int axis, int i, int j, int k) -> std::int64_t {
        const bool column = axis == 0 ? j == 1 && k <= 1 : axis == 1 ? i == 1 && k <= 1 : false;
        const int plane = axis == 0 ? i : j;
        if (column && plane == 1) return 10 + k;  // A_k
        if (column && plane == 2) return 20 + k;  // B_k
        return 1000000 * (axis + 1) + i * 10000 + j * 100 + k;
    };
    auto md = grid_model(g);
    md->mesh.listener = &md->emb;
    return md;
}

/// The patch with a face whose centroid is c.
Patch patch_at(const Model& md, const Vec3& c) {
    std::vector<HalfFace> faces;
    for (std::uint32_t p = 0; p < md.cx.n_patches(); ++p) {
        md.emb.patch_halffaces(md.mesh, Patch{p}, faces);
        for (const HalfFace h : faces) {
            const auto vs = md.mesh.hf_verts(h);
            if (((md.mesh.pos(vs[0]) + md.mesh.pos(vs[1]) + md.mesh.pos(vs[2])) / 3.0 - c).norm() < 1e-9) return Patch{p};
        }
    }
    return {};
}

/// The arc with an edge (a, b), or invalid.
Arc arc_on(const Model& md, Vert a, Vert b) {
    const Edge e = md.mesh.find_edge(a, b);
    return e.valid() ? md.emb.arc_of(e) : Arc{};
}

Vert vert_at(const Model& md, double x, double y, double z) {
    for (std::uint32_t v = 0; v < md.mesh.vert_capacity(); ++v)
        if (md.mesh.alive(Vert{v}) && md.mesh.pos(Vert{v}) == Vec3(x, y, z)) return Vert{v};
    return {};
}

}  // namespace

namespace {

/// The pillow_column(s)'s wall p (z = s, x, y in [s, 2s]) and its two arcs (via the corners (s,s,s) and
/// (2s,2s,s)).
struct Pillow {
    Patch p;
    Arc a, b;
};
Pillow find_pillow(const Model& md, int s = 2) {
    const double c = s;
    Pillow r;
    r.p = patch_at(md, Vec3(c + 2.0 / 3, c + 1.0 / 3, c));
    r.a = arc_on(md, vert_at(md, c, c, c), vert_at(md, c + 1, c, c));
    r.b = arc_on(md, vert_at(md, 2 * c, 2 * c, c), vert_at(md, 2 * c - 1, 2 * c, c));
    return r;
}

/// Zips p onto the stationary arc, applies the connectivity update, and checks the result (before and
/// after de-refinement).
void zip_and_check(Model& md, Patch p, Arc moving, ShiftStats& st, DirtyVerts& dirty) {
    const CollapseEmbeddingResult r = collapse_pillow_patch_embedding(md.mesh, md.emb, p, moving, st, dirty);
    REQUIRE_MESSAGE(r.ok(), std::string(to_string(r.why)), " ", std::string(r.stage ? r.stage : ""));
    for (std::uint32_t e = 0; e < md.mesh.edge_capacity(); ++e)
        if (md.mesh.alive(Edge{e})) REQUIRE(md.emb.arc_of(Edge{e}) != moving);
    for (std::uint32_t t = 0; t < md.mesh.tet_capacity(); ++t)
        if (md.mesh.alive(Tet{t}))
            for (int lf = 0; lf < 4; ++lf) REQUIRE(md.emb.patch_of(hf(Tet{t}, lf)) != p);
    collapse::collapse_pillow_patch_connectivity(md.cx, p, moving);
    check_valid_then_derefine(md, st, dirty);
}

}  // namespace

TEST_CASE("collapse_pillow_patch_embedding/the wall between two stacked blocks zips onto either of its arcs") {
    for (const bool move_a : {true, false}) {
        CAPTURE(move_a);
        auto md = pillow_column();
        const Pillow pl = find_pillow(*md);
        REQUIRE(pl.p.valid());
        REQUIRE(md->cx.patch_arcs[pl.p.v].size() == 2);
        REQUIRE(pl.a.valid());
        REQUIRE(pl.b.valid());
        REQUIRE(pl.a != pl.b);
        CHECK(md->cx.arc_patches[pl.a.v].size() == 3);  // p, A_0, A_1
        const Arc moving = move_a ? pl.a : pl.b, stationary = move_a ? pl.b : pl.a;
        std::vector<Edge> before, after;
        std::vector<Vert> verts;
        md->emb.arc_path(md->mesh, stationary, before, verts);
        ShiftStats st;
        DirtyVerts dirty;
        zip_and_check(*md, pl.p, moving, st, dirty);
        CHECK(st.arc_patch_shifts >= 8);  // p has 8 faces, each crossed once
        // the stationary arc keeps its path (renumbered: it is the arc on the same first edge)
        const Arc kept = md->emb.arc_of(before.front());
        REQUIRE(kept.valid());
        md->emb.arc_path(md->mesh, kept, after, verts);
        CHECK(after == before);
    }
}

TEST_CASE("collapse_pillow_patch_embedding/a finer pillow (s = 3) after random shifts of its arcs and of p") {
    for (const unsigned seed : {1u, 2u, 3u}) {
        CAPTURE(seed);
        auto md = pillow_column(3);
        const Pillow pl = find_pillow(*md, 3);
        REQUIRE(pl.p.valid());
        REQUIRE(pl.a.valid());
        REQUIRE(pl.b.valid());
        std::mt19937_64 rng(seed);
        ShiftStats st;
        DirtyVerts dirty;
        std::vector<Edge> edges;
        std::vector<Vert> verts;
        std::vector<HalfFace> faces;
        int done = 0;
        for (int i = 0; i < 40; ++i) {
            if (rng() % 2) {
                const Arc x = rng() % 2 ? pl.a : pl.b;
                md->emb.arc_path(md->mesh, x, edges, verts);
                shift_detail::Wheel w;
                w.load(md->mesh, edges[rng() % edges.size()]);
                done += arc_patch_shift(md->mesh, md->emb, x, w.any(static_cast<int>(rng() % static_cast<unsigned>(w.n_faces()))),
                                        st, dirty).ok();
            } else {
                md->emb.patch_halffaces(md->mesh, pl.p, faces);
                const HalfFace h = faces[rng() % faces.size()];
                const Tet c = rng() % 2 && md->mesh.opp(h).valid() ? tet_of(md->mesh.opp(h)) : tet_of(h);
                done += patch_shift(md->mesh, md->emb, pl.p, c, st, dirty).ok();
            }
            REQUIRE(violations(*md).empty());
        }
        derefine(md->mesh, dirty, st);
        REQUIRE(done > 10);
        zip_and_check(*md, pl.p, seed % 2 ? pl.a : pl.b, st, dirty);
    }
}

TEST_CASE("collapse_pillow_patch_embedding/refusals before any change") {
    auto md = pillow_column();
    const Pillow pl = find_pillow(*md);
    REQUIRE(pl.p.valid());
    ShiftStats st;
    DirtyVerts dirty;
    const std::uint32_t tets = md->mesh.n_tets();
    CHECK(collapse_pillow_patch_embedding(md->mesh, md->emb, Patch{}, pl.a, st, dirty).why == ShiftRefusal::bad_id);
    // an arc not on p, and a patch that is not a pillow
    const Patch side = md->cx.arc_patches[pl.a.v][0] == pl.p ? md->cx.arc_patches[pl.a.v][1] : md->cx.arc_patches[pl.a.v][0];
    CHECK(collapse_pillow_patch_embedding(md->mesh, md->emb, side, pl.a, st, dirty).why == ShiftRefusal::not_incident);
    const Arc elsewhere = arc_on(*md, vert_at(*md, 0, 0, 0), vert_at(*md, 1, 0, 0));
    CHECK(collapse_pillow_patch_embedding(md->mesh, md->emb, pl.p, elsewhere, st, dirty).why == ShiftRefusal::not_incident);
    // the moving arc must be free, and so must every patch dragged along
    md->cx.arc_flags[pl.a.v] |= flag_singular;
    CHECK(collapse_pillow_patch_embedding(md->mesh, md->emb, pl.p, pl.a, st, dirty).why == ShiftRefusal::fixed_cell);
    md->cx.arc_flags[pl.a.v] &= static_cast<std::uint8_t>(~flag_singular);
    md->cx.patch_flags[side.v] |= flag_feature;
    CHECK(collapse_pillow_patch_embedding(md->mesh, md->emb, pl.p, pl.a, st, dirty).why == ShiftRefusal::fixed_cell);
    md->cx.patch_flags[side.v] &= static_cast<std::uint8_t>(~flag_feature);
    // a feature pillow stays
    md->cx.patch_flags[pl.p.v] |= flag_feature;
    CHECK(collapse_pillow_patch_embedding(md->mesh, md->emb, pl.p, pl.a, st, dirty).why == ShiftRefusal::fixed_cell);
    md->cx.patch_flags[pl.p.v] &= static_cast<std::uint8_t>(~flag_feature);
    CHECK(md->mesh.n_tets() == tets);
    CHECK(st.arc_shifts == 0);
    CHECK(violations(*md).empty());
}

TEST_CASE("collapse_pillow_patch_embedding/the connectivity update alone leaves the embedding invalid") {
    auto md = pillow_column();
    const Pillow pl = find_pillow(*md);
    REQUIRE(pl.p.valid());
    collapse::collapse_pillow_patch_connectivity(md->cx, pl.p, pl.a);
    CHECK_FALSE(violations(*md).empty());
}

TEST_CASE("node_merge/an arc between two interior nodes collapses by edge collapses alone") {
    // two edges from (2,2,2) to (4,2,2): both steps are tet-mesh edge collapses, no refinement; the same
    // arc by NODEARCPATCHSHIFT refines (the comparison shows the merge is what ran)
    std::uint64_t splits[2] = {0, 0};
    for (const bool merge : {true, false}) {
        CAPTURE(merge);
        auto md = cells(3, 2, 2, 2);
        const Node a = node_at(*md, 2, 2, 2), b = node_at(*md, 4, 2, 2);
        const HalfArc h = halfarc_between(*md, a, b);
        REQUIRE(h.valid());
        const std::uint32_t tets = md->mesh.n_tets();
        ShiftStats st;
        DirtyVerts dirty;
        collapse_arc_and_check(*md, h, st, dirty, merge);
        splits[merge ? 0 : 1] = st.edge_splits + st.face_splits + st.tet_splits;
        CHECK(md->cx.node_halfarcs[node_at(*md, 4, 2, 2).v].size() == 10);
        if (merge) {
            CHECK(st.node_merges + st.arc_merges == 2);  // the inner vertex may go first, by shrink_arc
            CHECK(st.node_arc_patch_shifts == 0);
            CHECK(md->mesh.n_tets() < tets);  // each collapse frees the ring of its edge
        } else {
            CHECK(st.node_merges == 0);
        }
    }
    CHECK(splits[0] == 0);
    CHECK(splits[1] > 0);
}

TEST_CASE("node_merge/refusals change nothing") {
    auto md = cells(2, 2, 2, 3);
    const Node centre = node_at(*md, 3, 3, 3), top = node_at(*md, 3, 3, 6);
    REQUIRE(centre.valid());
    REQUIRE(top.valid());
    const std::uint32_t tets = md->mesh.n_tets(), verts = md->mesh.n_verts();
    ShiftStats st;
    const HalfArc up = halfarc_between(*md, centre, top);
    const Edge e_centre = up.reversed() ? md->emb.arc_last(up.arc()) : md->emb.arc_first(up.arc());
    // a feature arc is a curve the collapse would move: the collapsing arc itself refuses both directions
    md->cx.arc_flags[up.arc().v] |= flag_feature;
    CHECK(node_merge(md->mesh, md->emb, centre, e_centre, st) == ShiftRefusal::fixed_cell);
    md->cx.arc_flags[up.arc().v] &= static_cast<std::uint8_t>(~flag_feature);
    CHECK(st.merge_refused[static_cast<int>(NodeMergeRefusal::curve)] == 1);
    // a boundary node moves only where the boundary around it stays flat: top (centre of the domain's top
    // face) along its arc towards +x, after lifting a neighbour off the top plane
    const Vert vt = md->emb.node_vert(top), w = vert_at(*md, 4, 3, 6), lifted = vert_at(*md, 4, 4, 6);
    REQUIRE(w.valid());
    REQUIRE(lifted.valid());
    const Edge e_top = md->mesh.find_edge(vt, w);
    REQUIRE(e_top.valid());
    REQUIRE(md->emb.arc_of(e_top).valid());
    REQUIRE(md->mesh.find_edge(vt, lifted).valid());
    md->mesh.vert_pos[lifted.v].z() += 0.1;
    CHECK(node_merge(md->mesh, md->emb, top, e_top, st) == ShiftRefusal::fixed_cell);
    CHECK(st.merge_refused[static_cast<int>(NodeMergeRefusal::not_flat)] == 2);  // both directions touch the lifted vertex
    // an edge that is not the end edge of one of the node's arcs
    CHECK(node_merge(md->mesh, md->emb, top, e_centre, st) == ShiftRefusal::not_incident);
    CHECK(md->mesh.n_tets() == tets);
    CHECK(md->mesh.n_verts() == verts);
    CHECK(st.node_merges == 0);
    CHECK(violations(*md).empty());
    // the plain case is taken: the centre moves up by one edge
    CHECK(node_merge(md->mesh, md->emb, centre, e_centre, st) == ShiftRefusal::none);
    CHECK(st.node_merges == 1);
    CHECK(md->mesh.n_verts() == verts - 1);
    CHECK(md->emb.node_vert(centre) == vert_at(*md, 3, 3, 4));
    CHECK(violations(*md).empty());
}

TEST_CASE("node_merge/with a feature arc at the node, the arc's next vertex comes to the node instead") {
    auto md = cells(2, 2, 2, 3);
    const Node centre = node_at(*md, 3, 3, 3), top = node_at(*md, 3, 3, 6);
    const HalfArc up = halfarc_between(*md, centre, top);
    REQUIRE(up.valid());
    const Edge e = up.reversed() ? md->emb.arc_last(up.arc()) : md->emb.arc_first(up.arc());
    const Arc other = md->cx.node_halfarcs[centre.v][0].arc() == up.arc() ? md->cx.node_halfarcs[centre.v][1].arc()
                                                                         : md->cx.node_halfarcs[centre.v][0].arc();
    md->cx.arc_flags[other.v] |= flag_feature;  // the centre may not move: its feature arc would bend
    const Vert v = md->emb.node_vert(centre);
    const Vec3 at = md->mesh.pos(v);
    ShiftStats st;
    REQUIRE(node_merge(md->mesh, md->emb, centre, e, st) == ShiftRefusal::none);
    CHECK(st.merge_refused[static_cast<int>(NodeMergeRefusal::curve)] == 1);  // v onto w refused first
    CHECK(md->emb.node_vert(centre) == v);
    CHECK(md->mesh.pos(v) == at);
    CHECK_FALSE(vert_at(*md, 3, 3, 4).valid());  // w is gone
    const Edge e2 = up.reversed() ? md->emb.arc_last(up.arc()) : md->emb.arc_first(up.arc());
    REQUIRE(e2.valid());
    CHECK((md->mesh.edge_v(e2, 0) == v || md->mesh.edge_v(e2, 1) == v));
    const std::string why = violations(*md);
    CHECK_MESSAGE(why.empty(), why);
}


TEST_CASE("node_merge/a boundary node moves inside its flat face and the domain keeps its shape") {
    // top (centre of the top face) along its top-face arc towards +x: the boundary faces at top stay in
    // the plane z = 6, so the domain's volume is unchanged and no boundary vertex left the plane
    auto md = cells(2, 2, 2, 3);
    const Node top = node_at(*md, 3, 3, 6);
    REQUIRE(top.valid());
    const Vert w = vert_at(*md, 4, 3, 6);
    const Edge e = md->mesh.find_edge(md->emb.node_vert(top), w);
    REQUIRE(e.valid());
    REQUIRE(md->emb.arc_of(e).valid());
    const double vol = fixtures::total_volume6(md->mesh);
    ShiftStats st;
    REQUIRE(node_merge(md->mesh, md->emb, top, e, st) == ShiftRefusal::none);
    CHECK(md->emb.node_vert(top) == w);
    CHECK(fixtures::total_volume6(md->mesh) == doctest::Approx(vol).epsilon(1e-12));
    for (std::uint32_t v = 0; v < md->mesh.vert_capacity(); ++v)
        if (md->mesh.alive(Vert{v}) && md->mesh.is_boundary(Vert{v})) {
            const Vec3 p = md->mesh.pos(Vert{v});
            CHECK((p.x() == 0 || p.x() == 6 || p.y() == 0 || p.y() == 6 || p.z() == 0 || p.z() == 6));
        }
    const std::string v = violations(*md);
    CHECK_MESSAGE(v.empty(), v);
}

namespace {

/// The edge of h's arc at h's first node (the edge an arc collapse along h starts with).
Edge first_edge(const Model& md, HalfArc h) { return h.reversed() ? md.emb.arc_last(h.arc()) : md.emb.arc_first(h.arc()); }

/// Whether m's tets around `from` and `to` stay strictly positive with the two merged at p (the tets on
/// edge (from, to) vanish): the collapse of (from, to) with the merged vertex at p.
bool merge_positive_at(const TetMesh& m, Vert from, Vert to, const Vec3& p) {
    std::vector<Tet> star;
    for (const Vert x : {from, to}) {
        const Vert y = x == from ? to : from;
        m.vert_star(x, star);
        for (const Tet t : star) {
            if (m.local_vert(t, y) >= 0) continue;
            std::array<Vec3, 4> c;
            for (int i = 0; i < 4; ++i) c[i] = m.vert(t, i) == x ? p : m.pos(m.vert(t, i));
            if (orient3d(c[0], c[1], c[2], c[3]) <= 0) return false;
        }
    }
    return true;
}

}  // namespace

TEST_CASE("node_merge/where both ends' stars would invert, the merged vertex goes to an inner point of the edge") {
    // the arc from (2,2,2) to (4,2,2), its first edge (v, w); two free vertices are pushed (their own stars
    // still positive) to where the merge inverts a tet with the merged vertex at either end but not at e's
    // midpoint: both plain directions are refused as slivers, and the merge runs with w slid to an inner
    // point first
    auto md = cells(3, 2, 2, 2);
    const Node a = node_at(*md, 2, 2, 2);
    const HalfArc h = halfarc_between(*md, a, node_at(*md, 4, 2, 2));
    REQUIRE(h.valid());
    TetMesh& m = md->mesh;
    const Edge e = first_edge(*md, h);
    const Vert v = md->emb.node_vert(a), w = m.edge_v(e, 0) == v ? m.edge_v(e, 1) : m.edge_v(e, 0);
    const Vec3 pv = m.pos(v), pw = m.pos(w), mid = 0.5 * (pv + pw);
    // pushes a free vertex of `around`'s star (not x) along one of the 26 grid directions, keeping its own
    // star positive and the merge at the midpoint, until `bad` holds; the vertex pushed, or invalid
    std::vector<Tet> star, star_c;
    auto push = [&](Vert around, Vert not_this, const std::function<bool()>& bad) {
        m.vert_star(around, star);
        for (const Tet t : star)
            for (int i = 0; i < 4; ++i) {
                const Vert c = m.vert(t, i);
                if (c == not_this || md->emb.node_of(c).valid() || md->emb.arc_edges_at(c) > 0 ||
                    md->emb.patch_faces_at(c) > 0)
                    continue;
                const Vec3 p0 = m.pos(c);
                m.vert_star(c, star_c);
                for (int d = 0; d < 27; ++d)
                    for (const double s : {0.3, 0.5, 0.7, 0.9}) {
                        const Vec3 dir(d % 3 - 1, d / 3 % 3 - 1, d / 9 - 1);
                        if (dir.isZero()) continue;
                        m.vert_pos[c.v] = p0 + s * dir;
                        bool positive = true;
                        for (const Tet u : star_c)
                            positive = positive && orient3d(m.pos(m.vert(u, 0)), m.pos(m.vert(u, 1)), m.pos(m.vert(u, 2)),
                                                             m.pos(m.vert(u, 3))) > 0;
                        if (positive && merge_positive_at(m, v, w, mid) && bad()) return c;
                        m.vert_pos[c.v] = p0;
                    }
            }
        return Vert{};
    };
    // one vertex makes the merge at w invert star(v)'s tets, another the merge at v star(w)'s
    const Vert x = push(v, Vert{}, [&] { return !merge_positive_at(m, v, w, pw); });
    REQUIRE(x.valid());
    const Vert y = push(w, x, [&] { return !merge_positive_at(m, v, w, pw) && !merge_positive_at(m, v, w, pv); });
    REQUIRE(y.valid());
    std::string why = violations(*md);
    REQUIRE_MESSAGE(why.empty(), why);
    const Vec3 px = m.pos(x), py = m.pos(y);
    const std::uint32_t verts = m.n_verts();
    ShiftStats st;
    REQUIRE(node_merge(m, md->emb, a, e, st) == ShiftRefusal::none);
    CHECK(st.merge_refused[static_cast<int>(NodeMergeRefusal::sliver)] == 2);  // both plain directions
    CHECK(st.node_merges == 1);
    CHECK(st.merges_inside == 1);
    CHECK(m.n_verts() == verts - 1);
    CHECK(m.pos(x) == px);  // nothing else moved
    CHECK(m.pos(y) == py);
    const Vert merged = md->emb.node_vert(a);
    REQUIRE(merged.valid());
    CHECK(m.pos(merged) != pv);
    CHECK(m.pos(merged) != pw);
    why = violations(*md);
    CHECK_MESSAGE(why.empty(), why);
}

TEST_CASE("shrink_arc/an arc loses inner vertices by collapses along it, its nodes stay") {
    // the arc from (3,3,3) to (6,3,3) has two inner vertices; both may go (each onto a neighbour along
    // the arc), the ends never move, the embedding stays valid for the same complex
    auto md = cells(3, 2, 2, 3);
    const Node a = node_at(*md, 3, 3, 3), b = node_at(*md, 6, 3, 3);
    const HalfArc h = halfarc_between(*md, a, b);
    REQUIRE(h.valid());
    std::vector<Edge> edges;
    std::vector<Vert> path;
    REQUIRE(md->emb.arc_path(md->mesh, h.arc(), edges, path));
    REQUIRE(edges.size() == 3);
    const Vert va = md->emb.node_vert(a), vb = md->emb.node_vert(b);
    ShiftStats st;
    const std::uint32_t merged = shrink_arc(md->mesh, md->emb, h.arc(), st);
    CHECK(merged > 0);
    CHECK(st.arc_merges == merged);
    REQUIRE(md->emb.arc_path(md->mesh, h.arc(), edges, path));
    CHECK(edges.size() == 3 - merged);
    CHECK(md->emb.node_vert(a) == va);
    CHECK(md->emb.node_vert(b) == vb);
    CHECK(md->mesh.pos(va) == Vec3(3, 3, 3));
    CHECK(md->mesh.pos(vb) == Vec3(6, 3, 3));
    const std::string why = violations(*md);
    CHECK_MESSAGE(why.empty(), why);
    // a feature arc keeps its vertices
    auto md2 = cells(3, 2, 2, 3);
    const HalfArc h2 = halfarc_between(*md2, node_at(*md2, 3, 3, 3), node_at(*md2, 6, 3, 3));
    REQUIRE(h2.valid());
    md2->cx.arc_flags[h2.arc().v] |= flag_feature;
    ShiftStats st2;
    CHECK(shrink_arc(md2->mesh, md2->emb, h2.arc(), st2) == 0);
}

namespace {

/// p's faces, its interior vertices (on no arc, no node) and its boundary vertices (on its two arcs).
struct PatchCensus {
    std::size_t faces = 0, interior = 0, boundary = 0;
};
PatchCensus census(const Model& md, Patch p) {
    std::vector<HalfFace> faces;
    md.emb.patch_halffaces(md.mesh, p, faces);
    std::vector<Vert> vs;
    for (const HalfFace h : faces)
        for (const Vert v : md.mesh.hf_verts(h)) vs.push_back(v);
    std::sort(vs.begin(), vs.end());
    vs.erase(std::unique(vs.begin(), vs.end()), vs.end());
    PatchCensus c;
    c.faces = faces.size();
    for (const Vert v : vs) ++(md.emb.on_arc(v) ? c.boundary : c.interior);
    return c;
}

}  // namespace

TEST_CASE("shrink_pillow_patch/interior and moving-arc vertices merge away, the stationary arc stays, the zipper finishes") {
    for (const bool move_a : {true, false}) {
        CAPTURE(move_a);
        auto md = pillow_column(3);
        const Pillow pl = find_pillow(*md, 3);
        REQUIRE(pl.p.valid());
        REQUIRE(pl.a.valid());
        REQUIRE(pl.b.valid());
        const Arc moving = move_a ? pl.a : pl.b, stationary = move_a ? pl.b : pl.a;
        const PatchCensus before = census(*md, pl.p);
        REQUIRE(before.interior == 4);  // the 4x4 grid of the wall x, y in [3, 6]
        REQUIRE(before.faces == 18);
        std::vector<Edge> s_before, s_after, m_before, m_after;
        std::vector<Vert> verts;
        md->emb.arc_path(md->mesh, stationary, s_before, verts);
        md->emb.arc_path(md->mesh, moving, m_before, verts);
        const double vol = fixtures::total_volume6(md->mesh);
        ShiftStats st;
        const std::uint32_t merged = shrink_pillow_patch(md->mesh, md->emb, pl.p, moving, st);
        CHECK(merged > 0);
        CHECK(st.patch_merges == merged);
        CHECK(st.edge_splits + st.face_splits + st.tet_splits == 0);
        std::string v = violations(*md);
        REQUIRE_MESSAGE(v.empty(), v);
        // p is still a disk bounded by the two arcs: faces = 2 interior + boundary - 2, and every merge
        // took one vertex off p's interior or the moving arc
        const PatchCensus after = census(*md, pl.p);
        CHECK(after.faces == 2 * after.interior + after.boundary - 2);
        md->emb.arc_path(md->mesh, moving, m_after, verts);
        CHECK(merged == (before.interior - after.interior) + (m_before.size() - m_after.size()));
        CHECK(after.faces < before.faces);
        md->emb.arc_path(md->mesh, stationary, s_after, verts);
        CHECK(s_after == s_before);
        CHECK(fixtures::total_volume6(md->mesh) == doctest::Approx(vol).epsilon(1e-12));  // interior moves only
        // the zipper then crosses only what is left of p
        DirtyVerts dirty;
        zip_and_check(*md, pl.p, moving, st, dirty);
        CHECK(st.arc_patch_shifts >= after.faces);
        CHECK(st.arc_patch_shifts < before.faces);
    }
}

TEST_CASE("shrink_pillow_patch/a fixed moving arc is left alone bit-identically") {
    auto md = pillow_column(3);
    const Pillow pl = find_pillow(*md, 3);
    REQUIRE(pl.a.valid());
    md->cx.arc_flags[pl.a.v] |= flag_feature;
    const std::vector<Vec3> pos_before(md->mesh.vert_pos.begin(), md->mesh.vert_pos.end());
    const std::uint32_t tets = md->mesh.n_tets();
    ShiftStats st;
    CHECK(shrink_pillow_patch(md->mesh, md->emb, pl.p, pl.a, st) == 0);
    CHECK(md->mesh.n_tets() == tets);
    CHECK(std::equal(pos_before.begin(), pos_before.end(), md->mesh.vert_pos.begin()));
}
