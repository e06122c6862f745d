// The embedding updates of the arc and pillow-patch collapses (paper Sec. 5.3). The complex side (Sec.
// 4.1, engine/collapse) is not used here: each test applies the connectivity update itself on the grid
// fixture's complex and then removes the dead cells by renumbering (drop_cells), so check_embedding sees
// exactly the complex the collapse leaves.
#include <doctest/doctest.h>

#include <algorithm>
#include <vector>

#include "core/str.hpp"
#include "embedded_grid.hpp"
#include "shift/collapse_embedding.hpp"
#include "shift/shift.hpp"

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
        if (md.mesh.pos(md.emb.node_vert(Node{n})) == Vec3(x, y, z)) return Node{n};
    return {};
}

/// The halfarc from node a to node b, or invalid.
HalfArc halfarc_between(const Model& md, Node a, Node b) {
    for (const HalfArc h : md.cx.node_halfarcs[a.v])
        if (md.cx.halfarc_to(h) == b) return h;
    return {};
}

/// Keeps the cells not listed (renumbered in order) and rewrites the complex's arrays and the embedding's
/// tags; the embedding's anchors are kept as they were (not rebuilt), so check_embedding judges them.
void drop_cells(Model& md, const std::vector<Node>& nodes, const std::vector<Arc>& arcs, const std::vector<Patch>& patches) {
    Complex& cx = md.cx;
    Embedding& emb = md.emb;
    auto keep_map = [](std::uint32_t n, auto dead) {
        std::vector<std::uint32_t> map(n, NONE);
        std::uint32_t k = 0;
        for (std::uint32_t i = 0; i < n; ++i)
            if (!dead(i)) map[i] = k++;
        return map;
    };
    auto in = [](const auto& v, std::uint32_t i) {
        return std::any_of(v.begin(), v.end(), [&](auto c) { return c.v == i; });
    };
    const auto nmap = keep_map(cx.n_nodes(), [&](std::uint32_t i) { return in(nodes, i); });
    const auto amap = keep_map(cx.n_arcs(), [&](std::uint32_t i) { return in(arcs, i); });
    const auto pmap = keep_map(cx.n_patches(), [&](std::uint32_t i) { return in(patches, i); });
    auto filter = [](auto& vec, const std::vector<std::uint32_t>& map) {
        std::decay_t<decltype(vec)> out;
        for (std::size_t i = 0; i < vec.size(); ++i)
            if (map[i] != NONE) out.push_back(vec[i]);
        vec = std::move(out);
    };
    // anchors of the survivors, under their new ids
    std::vector<Vert> node_vert;
    std::vector<std::pair<Edge, Edge>> arc_ends;
    std::vector<HalfFace> patch_anchor;
    for (std::uint32_t n = 0; n < cx.n_nodes(); ++n)
        if (nmap[n] != NONE) node_vert.push_back(emb.node_vert(Node{n}));
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a)
        if (amap[a] != NONE) arc_ends.emplace_back(emb.arc_first(Arc{a}), emb.arc_last(Arc{a}));
    for (std::uint32_t p = 0; p < cx.n_patches(); ++p)
        if (pmap[p] != NONE) patch_anchor.push_back(emb.patch_anchor(Patch{p}));
    std::vector<Tet> block_anchor;
    for (std::uint32_t b = 0; b < cx.n_blocks(); ++b) block_anchor.push_back(emb.block_anchor(Block{b}));

    for (auto& ends : cx.arc_node)
        for (Node& n : ends) n = Node{nmap[n.v]};
    filter(cx.node_flags, nmap);
    filter(cx.arc_node, amap), filter(cx.arc_flags, amap), filter(cx.arc_length, amap), filter(cx.arc_param_length, amap);
    for (auto& cycle : cx.patch_arcs) {
        std::vector<HalfArc> out;
        for (const HalfArc h : cycle)
            if (amap[h.arc().v] != NONE) out.emplace_back(Arc{amap[h.arc().v]}, h.reversed());
        cycle = std::move(out);
    }
    filter(cx.patch_arcs, pmap), filter(cx.patch_block, pmap), filter(cx.patch_side_begin, pmap);
    filter(cx.patch_side_dir, pmap), filter(cx.patch_flags, pmap), filter(cx.patch_rotation, pmap);
    for (auto& hps : cx.block_patches) {
        std::vector<HalfPatch> out;
        for (const HalfPatch hp : hps)
            if (pmap[hp.patch().v] != NONE) out.emplace_back(Patch{pmap[hp.patch().v]}, hp.side());
        hps = std::move(out);
    }
    cx.rebuild_incidence();

    auto& tg = emb.tags();
    for (auto& x : tg.vert)
        if (x != NONE) x = nmap[x];
    for (auto& x : tg.edge)
        if (x != NONE) x = amap[x];
    for (auto& x : tg.hf)
        if (x != NONE) x = pmap[x >> 1] == NONE ? NONE : 2 * pmap[x >> 1] + (x & 1u);
    emb.fit_cells();
    emb.rebuild(md.mesh);
    for (std::uint32_t n = 0; n < cx.n_nodes(); ++n) emb.set_node_vert(Node{n}, node_vert[n]);
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a) emb.set_arc_ends(Arc{a}, arc_ends[a].first, arc_ends[a].second);
    for (std::uint32_t p = 0; p < cx.n_patches(); ++p) emb.set_patch_anchor(Patch{p}, patch_anchor[p]);
    for (std::uint32_t b = 0; b < cx.n_blocks(); ++b) emb.set_block_anchor(Block{b}, block_anchor[b]);
}

/// Sec. 4.1 for an arc collapse, on the fixture's complex: every arc end at n_from moves to n_to, the arc
/// leaves its patches' cycles, and the arc and n_from are removed.
void collapse_arc_connectivity(Model& md, HalfArc h) {
    Complex& cx = md.cx;
    const Arc a = h.arc();
    const Node from = cx.halfarc_from(h), to = cx.halfarc_to(h);
    for (std::uint32_t b = 0; b < cx.n_arcs(); ++b)
        for (Node& n : cx.arc_node[b])
            if (n == from && b != a.v) n = to;
    for (auto& cycle : cx.patch_arcs)
        cycle.erase(std::remove_if(cycle.begin(), cycle.end(), [&](HalfArc x) { return x.arc() == a; }), cycle.end());
    drop_cells(md, {from}, {a}, {});
}

/// The embedding half of an arc collapse, its postconditions, and then the connectivity half and the check.
void collapse_arc_and_check(Model& md, HalfArc h, ShiftStats& st, DirtyVerts& dirty) {
    const Node from = md.cx.halfarc_from(h), to = md.cx.halfarc_to(h);
    std::vector<Edge> edges;
    std::vector<Vert> verts;
    REQUIRE(md.emb.arc_path(md.mesh, h.arc(), edges, verts));
    const CollapseEmbeddingResult r = collapse_arc_embedding(md.mesh, md.emb, h, st, dirty);
    REQUIRE_MESSAGE(r.ok(), std::string(to_string(r.why)), " ", std::string(r.stage ? r.stage : ""));
    CHECK(r.steps == edges.size());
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
    collapse_arc_connectivity(md, h);
    std::string v = violations(md);
    CHECK_MESSAGE(v.empty(), v);
    derefine(md.mesh, dirty, st);
    v = violations(md);
    CHECK_MESSAGE(v.empty(), v);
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
    ShiftStats st;
    DirtyVerts dirty;
    const std::uint32_t tets = md->mesh.n_tets();
    CHECK(collapse_arc_embedding(md->mesh, md->emb, HalfArc{}, st, dirty).why == ShiftRefusal::bad_id);
    // A.1: the boundary node never moves inward
    CHECK(collapse_arc_embedding(md->mesh, md->emb, halfarc_between(*md, top, centre), st, dirty).why ==
          ShiftRefusal::boundary_cell);
    md->cx.node_flags[centre.v] |= flag_critical;
    CHECK(collapse_arc_embedding(md->mesh, md->emb, halfarc_between(*md, centre, top), st, dirty).why ==
          ShiftRefusal::fixed_cell);
    md->cx.node_flags[centre.v] &= static_cast<std::uint8_t>(~flag_critical);
    // a singular arc at the moving node must not be dragged
    const Arc other = md->cx.node_halfarcs[centre.v][0].arc() == halfarc_between(*md, centre, top).arc()
                          ? md->cx.node_halfarcs[centre.v][1].arc()
                          : md->cx.node_halfarcs[centre.v][0].arc();
    md->cx.arc_flags[other.v] |= flag_singular;
    CHECK(collapse_arc_embedding(md->mesh, md->emb, halfarc_between(*md, centre, top), st, dirty).why ==
          ShiftRefusal::fixed_cell);
    md->cx.arc_flags[other.v] &= static_cast<std::uint8_t>(~flag_singular);
    CHECK(md->mesh.n_tets() == tets);
    CHECK(st.node_shifts == 0);
    CHECK(violations(*md).empty());
}

TEST_CASE("collapse_arc_embedding/the connectivity update alone leaves the embedding invalid (the check has teeth)") {
    auto md = cells(2, 2, 2, 2);
    const HalfArc h = halfarc_between(*md, node_at(*md, 2, 2, 2), node_at(*md, 2, 2, 4));
    REQUIRE(h.valid());
    collapse_arc_connectivity(*md, h);
    CHECK_FALSE(violations(*md).empty());
}
