// ARCPATCHSHIFT (Alg. 1): the arc moves across one face and every patch around the old edge follows,
// with the last successor taking the face and rules II/III refining exactly where a sweep would overlap.
#include <doctest/doctest.h>

#include <algorithm>
#include <random>

#include "check/check_embedding.hpp"
#include "check/check_topology.hpp"
#include "core/str.hpp"
#include "embedded_grid.hpp"
#include "io/build_model.hpp"
#include "io/hexex.hpp"
#include "test_files.hpp"
#include "shift/shift.hpp"
#include "shift/wheel.hpp"

using namespace hexc;
using fixtures::grid_model;
using fixtures::GridSpec;
using fixtures::octants;
using fixtures::violations;
using shift_detail::Wheel;
using test_files::data_root;
using test_files::files_under;

namespace {

/// 2 x 2 x 2 coarse cells, one block per column: the interior arc along z at x = y = s is a cross of 4
/// patches, each spanning both layers (labels ignore the z cell except on the z planes).
std::unique_ptr<Model> cross(int s = 2) {
    GridSpec g;
    g.gx = 2;
    g.gy = 2;
    g.gz = 2;
    g.patch_label = [](int axis, int i, int j, int k) -> std::int64_t {
        return axis * 1000000 + i * 10000 + j * 100 + (axis == 2 ? k : 0);
    };
    g.s = s;
    g.block_of_cell = [](int i, int j, int) { return static_cast<std::uint32_t>(i + 2 * j); };
    auto md = grid_model(g);
    md->mesh.listener = &md->emb;
    return md;
}

/// The interior arc with 4 patches (the cross's axis).
Arc axis_arc(const Model& md) {
    for (std::uint32_t a = 0; a < md.cx.n_arcs(); ++a)
        if (md.cx.arc_patches[a].size() == 4 && !(md.cx.arc_flags[a] & flag_boundary)) return Arc{a};
    return Arc{};
}

/// An edge of arc a whose two vertices are both off the boundary when possible (else any).
Edge inner_edge(const Model& md, Arc a) {
    std::vector<Edge> edges;
    std::vector<Vert> verts;
    md.emb.arc_path(md.mesh, a, edges, verts);
    for (const Edge e : edges)
        if (!md.mesh.is_boundary(md.mesh.edge_v(e, 0)) && !md.mesh.is_boundary(md.mesh.edge_v(e, 1))) return e;
    return edges.front();
}

/// A spoke of the wheel around e whose face is in a patch (want_patch) or not.
HalfFace spoke(const Model& md, Edge e, bool want_patch) {
    Wheel w;
    w.load(md.mesh, e);
    for (int i = 0; i < w.n_faces(); ++i)
        if (md.emb.patch_of(w.any(i)).valid() == want_patch) return w.any(i);
    return {};
}

std::uint32_t faces_of(const Model& md, Patch p) {
    std::vector<HalfFace> f;
    md.emb.patch_halffaces(md.mesh, p, f);
    return static_cast<std::uint32_t>(f.size());
}

/// The fixture sets no flags: flags the boundary patches and arcs by geometry (it has no T-mesh frames,
/// so no creases).
void flag_boundary_cells(Model& md) {
    for (std::uint32_t p = 0; p < md.cx.n_patches(); ++p)
        if (md.cx.is_boundary(Patch{p})) md.cx.patch_flags[p] |= flag_boundary;
    for (std::uint32_t b = 0; b < md.cx.n_arcs(); ++b)
        if (md.mesh.is_boundary(md.emb.arc_first(Arc{b}))) md.cx.arc_flags[b] |= flag_boundary;
}

}  // namespace

TEST_CASE("arc_patch_shift/across a patch face: that patch shrinks, its coplanar continuation grows") {
    auto md = cross();
    const Arc a = axis_arc(*md);
    REQUIRE(a.valid());
    const Edge e = inner_edge(*md, a);
    const HalfFace f = spoke(*md, e, true);
    REQUIRE(f.valid());
    const Patch q0 = md->emb.patch_of(f);
    const std::uint32_t q0_faces = faces_of(*md, q0);
    ShiftStats st;
    DirtyVerts dirty;
    const ArcPatchShiftResult r = arc_patch_shift(md->mesh, md->emb, a, f, st, dirty);
    REQUIRE_MESSAGE(r.ok(), std::string(to_string(r.why)));
    CHECK(md->emb.arc_of(e) != a);
    CHECK(r.swept == 2);                  // the two perpendicular patches wrap around their runs
    REQUIRE(r.successor.valid());
    CHECK(r.successor != q0);
    CHECK(faces_of(*md, q0) == q0_faces - 1);
    CHECK(md->emb.patch_of(f) == r.successor);  // e is now inside the successor
    CHECK(md->emb.arc_edges_at(r.apex) == 2);
    const std::string v = violations(*md);
    CHECK_MESSAGE(v.empty(), v);
}

TEST_CASE("arc_patch_shift/into a block: every patch follows, the farther ones inside the nearer (rule II)") {
    auto md = cross();
    const Arc a = axis_arc(*md);
    const Edge e = inner_edge(*md, a);
    const HalfFace f = spoke(*md, e, false);
    REQUIRE(f.valid());
    ShiftStats st;
    DirtyVerts dirty;
    const ArcPatchShiftResult r = arc_patch_shift(md->mesh, md->emb, a, f, st, dirty);
    REQUIRE_MESSAGE(r.ok(), std::string(to_string(r.why)));
    CHECK(r.swept == 3);          // 4 patches: 3 sweep, J takes f
    // rule II: the third sweep runs inside the second, whose patch now holds the run's spokes' outer
    // vertices: without the splits it would overlap that patch
    CHECK(st.by_rule[1] >= 1);
    CHECK(st.by_rule[2] == 0);
    CHECK(dirty.size() == st.face_splits + st.tet_splits);
    CHECK(md->emb.patch_of(f) == r.successor);
    std::string v = violations(*md);
    CHECK_MESSAGE(v.empty(), v);
    derefine(md->mesh, dirty, st);
    v = violations(*md);
    CHECK_MESSAGE(v.empty(), v);
}

TEST_CASE("arc_patch_shift/rule III: an apex on another cell is split away (1:3) first") {
    auto md = cross(1);  // s = 1: every apex next to the axis lies on a patch or the boundary
    const Arc a = axis_arc(*md);
    REQUIRE(a.valid());
    const Edge e = inner_edge(*md, a);
    const HalfFace f = spoke(*md, e, false);
    REQUIRE(f.valid());
    Vert apex;
    for (const Vert x : md->mesh.hf_verts(f))
        if (x != md->mesh.edge_v(e, 0) && x != md->mesh.edge_v(e, 1)) apex = x;
    // the overlap rule III prevents: moved onto the apex, the arc would touch the cells already there
    REQUIRE((md->emb.patch_faces_at(apex) > 0 || md->emb.arc_edges_at(apex) > 0));
    ShiftStats st;
    DirtyVerts dirty;
    const std::uint32_t verts = md->mesh.vert_capacity();
    const ArcPatchShiftResult r = arc_patch_shift(md->mesh, md->emb, a, f, st, dirty);
    REQUIRE_MESSAGE(r.ok(), std::string(to_string(r.why)));
    CHECK(st.by_rule[2] == 1);
    CHECK(r.apex.v >= verts);  // the arc runs over the split vertex, not over the old apex
    const std::string v = violations(*md);
    CHECK_MESSAGE(v.empty(), v);
}

TEST_CASE("arc_patch_shift/refusals leave the mesh and the embedding as they were") {
    auto md = cross();
    const Arc a = axis_arc(*md);
    const Edge e = inner_edge(*md, a);
    const HalfFace f = spoke(*md, e, false);
    ShiftStats st;
    DirtyVerts dirty;
    const std::uint32_t tets = md->mesh.n_tets();
    CHECK(arc_patch_shift(md->mesh, md->emb, Arc{999}, f, st, dirty).why == ShiftRefusal::bad_id);
    // a face without an edge of a
    HalfFace far;
    for (std::uint32_t t = 0; t < md->mesh.n_tets() && !far.valid(); ++t)
        for (int lf = 0; lf < 4 && !far.valid(); ++lf) {
            bool touches = false;
            for (const auto k : local::face_edge[lf]) touches |= md->emb.arc_of(md->mesh.edge(Tet{t}, k)) == a;
            if (!touches) far = hf(Tet{t}, lf);
        }
    CHECK(arc_patch_shift(md->mesh, md->emb, a, far, st, dirty).why == ShiftRefusal::not_incident);
    // feature arcs never move
    md->cx.arc_flags[a.v] |= flag_feature;
    CHECK(arc_patch_shift(md->mesh, md->emb, a, f, st, dirty).why == ShiftRefusal::fixed_cell);
    md->cx.arc_flags[a.v] &= static_cast<std::uint8_t>(~flag_feature);
    // nor singular ones (their image is the singularity, Sec. 7.3)
    md->cx.arc_flags[a.v] |= flag_singular;
    CHECK(arc_patch_shift(md->mesh, md->emb, a, f, st, dirty).why == ShiftRefusal::fixed_cell);
    md->cx.arc_flags[a.v] &= static_cast<std::uint8_t>(~flag_singular);
    // a feature patch around the arc may neither sweep nor take f
    const Patch q = md->emb.patch_of(spoke(*md, e, true));
    md->cx.patch_flags[q.v] |= flag_feature;
    CHECK(arc_patch_shift(md->mesh, md->emb, a, f, st, dirty).why == ShiftRefusal::fixed_cell);
    md->cx.patch_flags[q.v] &= static_cast<std::uint8_t>(~flag_feature);
    // a boundary arc only across a boundary face
    for (std::uint32_t b = 0; b < md->cx.n_arcs(); ++b) {
        if (!(md->cx.arc_flags[b] & flag_boundary)) continue;
        const Edge be = md->emb.arc_first(Arc{b});
        Wheel w;
        w.load(md->mesh, be);
        if (w.n_tets() < 2) continue;
        const HalfFace inner = w.plus(1);
        CHECK(arc_patch_shift(md->mesh, md->emb, Arc{b}, inner, st, dirty).why == ShiftRefusal::boundary_cell);
        break;
    }
    CHECK(md->mesh.n_tets() == tets);
    CHECK(st.arc_patch_shifts == 0);
    CHECK(st.patch_shifts == 0);
    CHECK(violations(*md).empty());
}

namespace {

/// A boundary arc bent across the boundary face at one of its edges (u, v).
struct BoundaryBend {
    Arc a;
    Vert u, v;
    ArcPatchShiftResult r;
};

/// Bends the first boundary arc with at least `min_patches` patches that can move across the boundary face
/// at one of its edges (arc invalid when none could).
BoundaryBend bend_boundary_arc(Model& md, std::size_t min_patches, ShiftStats& st, DirtyVerts& dirty) {
    std::vector<Edge> edges;
    std::vector<Vert> verts;
    for (std::uint32_t b = 0; b < md.cx.n_arcs(); ++b) {
        if (!(md.cx.arc_flags[b] & flag_boundary) || md.cx.arc_patches[b].size() < min_patches) continue;
        md.emb.arc_path(md.mesh, Arc{b}, edges, verts);
        for (const Edge e : edges) {
            Wheel w;
            w.load(md.mesh, e);
            REQUIRE_FALSE(w.closed);
            const Vert u = md.mesh.edge_v(e, 0), v = md.mesh.edge_v(e, 1);
            const ArcPatchShiftResult r = arc_patch_shift(md.mesh, md.emb, Arc{b}, w.plus(0), st, dirty);
            if (r.ok()) return {Arc{b}, u, v, r};
        }
    }
    return {};
}

}  // namespace

TEST_CASE("arc_patch_shift/a boundary arc moves across a boundary face, its boundary successor takes it") {
    auto md = cross();
    flag_boundary_cells(*md);
    ShiftStats st;
    DirtyVerts dirty;
    const BoundaryBend bend = bend_boundary_arc(*md, 0, st, dirty);
    REQUIRE(bend.a.valid());
    CHECK(md->cx.is_boundary(bend.r.successor));
    const std::string v = violations(*md);
    CHECK_MESSAGE(v.empty(), v);
}

TEST_CASE("arc_patch_shift/random sequences on the cross with de-refinement stay valid and bounded") {
    auto md = cross();
    const Arc a = axis_arc(*md);
    const std::uint32_t t0 = md->mesh.n_tets();
    std::mt19937_64 rng(7);
    ShiftStats st;
    DirtyVerts dirty;
    std::vector<Edge> edges;
    std::vector<Vert> verts;
    int done = 0;
    for (int i = 0; i < 200; ++i) {
        md->emb.arc_path(md->mesh, a, edges, verts);
        const Edge e = edges[rng() % edges.size()];
        Wheel w;
        w.load(md->mesh, e);
        const HalfFace f = w.any(static_cast<int>(rng() % static_cast<unsigned>(w.n_faces())));
        const std::uint32_t tets = md->mesh.n_tets();
        const ArcPatchShiftResult r = arc_patch_shift(md->mesh, md->emb, a, f, st, dirty);
        if (!r.ok()) {
            REQUIRE_MESSAGE(md->mesh.n_tets() == tets, "op ", i, " refused (", std::string(to_string(r.why)), ") but changed the mesh; tets ", tets, " dirty ", dirty.size(), " done ", done);
            continue;
        }
        ++done;
        const std::string v = violations(*md);
        REQUIRE_MESSAGE(v.empty(), "op ", i, ": ", v);
        if (i % 8 == 7) {
            derefine(md->mesh, dirty, st);
            const std::string x = violations(*md);
            REQUIRE_MESSAGE(x.empty(), "derefine after op ", i, ": ", x);
        }
    }
    derefine(md->mesh, dirty, st);
    MESSAGE(done, " arc_patch_shifts, ", st.patch_shifts, " tet toggles, ", st.face_splits, " face / ", st.tet_splits,
            " tet splits, ", st.collapses, " collapses; tets ", t0, " -> ", md->mesh.n_tets());
    CHECK(done > 50);
    CHECK(violations(*md).empty());
}

namespace {

/// Every interior face that is in no patch has one chart on both sides (blocks live in one chart each).
std::string chart_problem(const Model& md) {
    const TetMesh& m = md.mesh;
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t) {
        if (!m.alive(Tet{t})) continue;
        for (int lf = 0; lf < 4; ++lf) {
            const HalfFace h = hf(Tet{t}, lf), o = m.opp(h);
            if (!o.valid() || md.emb.patch_of(h).valid()) continue;
            const Tet n = tet_of(o);
            for (int i = 0; i < 4; ++i)
                if (i != lf && m.tet_uvw[4 * t + i] != m.tet_uvw[4 * n.v + m.local_vert(n, m.vert(Tet{t}, i))])
                    return str("tet ", t, " face ", lf, ": the charts of tets ", t, " and ", n.v, " differ");
        }
    }
    return {};
}

}  // namespace

TEST_CASE("arc_patch_shift/on a real sample with chart transitions: tets moved between charts are transported") {
    const auto files = files_under(data_root() / "mc3d-samples", ".hexex");
    const auto it = std::find_if(files.begin(), files.end(),
                                 [](const std::filesystem::path& p) { return p.filename() == "fanpart_MC.hexex"; });
    if (it == files.end()) {
        MESSAGE("fanpart_MC.hexex not found under ", (data_root() / "mc3d-samples").string(), " (set HEXCOLLAPSE_DATA); skipping");
        return;
    }
    io::HexexModel hm = io::read_hexex(*it);
    auto md = io::build_model(hm);
    md->mesh.listener = &md->emb;
    std::size_t rotated = 0;
    for (std::uint32_t p = 0; p < md->cx.n_patches(); ++p) rotated += md->cx.patch_rotation[p] != kRotIdentity;
    REQUIRE(rotated > 0);
    REQUIRE(chart_problem(*md).empty());
    std::mt19937_64 rng(5);
    ShiftStats st;
    DirtyVerts dirty;
    std::vector<Edge> edges;
    std::vector<Vert> verts;
    std::vector<HalfFace> faces;
    int patch_ops = 0, arc_ops = 0, across_rotation = 0;
    for (int i = 0; i < 300; ++i) {
        if (rng() % 2) {
            const Patch p{static_cast<std::uint32_t>(rng() % md->cx.n_patches())};
            md->emb.patch_halffaces(md->mesh, p, faces);
            const HalfFace h = faces[rng() % faces.size()];
            const Tet c = (rng() & 1u) && md->mesh.opp(h).valid() ? tet_of(md->mesh.opp(h)) : tet_of(h);
            if (!patch_shift(md->mesh, md->emb, p, c, st, dirty).ok()) continue;
            ++patch_ops;
            across_rotation += md->cx.patch_rotation[p.v] != kRotIdentity;
        } else {
            const Arc a{static_cast<std::uint32_t>(rng() % md->cx.n_arcs())};
            md->emb.arc_path(md->mesh, a, edges, verts);
            Wheel w;
            w.load(md->mesh, edges[rng() % edges.size()]);
            const HalfFace f = w.any(static_cast<int>(rng() % static_cast<unsigned>(w.n_faces())));
            const ArcPatchShiftResult r = arc_patch_shift(md->mesh, md->emb, a, f, st, dirty);
            REQUIRE(r.why != ShiftRefusal::refinement_failed);
            if (!r.ok()) continue;
            ++arc_ops;
        }
        const std::string v = violations(*md);
        REQUIRE_MESSAGE(v.empty(), "op ", i, ": ", v);
        const std::string c = chart_problem(*md);
        REQUIRE_MESSAGE(c.empty(), "op ", i, ": ", c);
        if (i % 16 == 15) derefine(md->mesh, dirty, st);
    }
    MESSAGE(patch_ops, " patch_shifts (", across_rotation, " across a rotated patch), ", arc_ops, " arc_patch_shifts on fanpart");
    CHECK(patch_ops > 20);
    CHECK(arc_ops > 5);
    CHECK(across_rotation > 0);
}

namespace {

Node centre_node(const Model& md) {
    for (std::uint32_t n = 0; n < md.cx.n_nodes(); ++n)
        if (md.cx.node_halfarcs[n].size() == 6) return Node{n};
    return Node{};
}

/// The end edge at n of the halfarc h leaving n.
Edge end_edge(const Model& md, HalfArc h) { return h.reversed() ? md.emb.arc_last(h.arc()) : md.emb.arc_first(h.arc()); }

}  // namespace

TEST_CASE("node_arc_patch_shift/the centre node of 8 blocks moves one edge along each of its arcs") {
    for (int k = 0; k < 6; ++k) {
        CAPTURE(k);
        auto md = octants();
        const Node n = centre_node(*md);
        REQUIRE(n.valid());
        const HalfArc h = md->cx.node_halfarcs[n.v][k];
        const Edge e = end_edge(*md, h);
        const Vert v = md->emb.node_vert(n);
        const std::uint32_t tets0 = md->mesh.n_tets();
        ShiftStats st;
        DirtyVerts dirty;
        const NodeArcPatchShiftResult r = node_arc_patch_shift(md->mesh, md->emb, n, e, st, dirty);
        REQUIRE_MESSAGE(r.ok(), std::string(to_string(r.why)));
        CHECK(md->emb.node_vert(n) != v);
        CHECK(r.arcs_reconnected == 5);
        // rule I: the fans at the centre have outer vertices on the other arcs (s = 2): split first
        CHECK(st.by_rule[0] > 0);
        CHECK_FALSE(md->emb.on_patch(v));
        std::string x = violations(*md);
        CHECK_MESSAGE(x.empty(), x);
        derefine(md->mesh, dirty, st);
        x = violations(*md);
        CHECK_MESSAGE(x.empty(), x);
        const std::uint32_t tets_before_derefine = md->mesh.n_tets();
        MESSAGE("arcs ", r.arcs_reconnected, ", domes ", r.domes, ", splits e/f/t ", st.edge_splits, "/", st.face_splits,
                "/", st.tet_splits, " by rule ", st.by_rule[0], "/", st.by_rule[1], "/", st.by_rule[2], "/", st.by_rule[3],
                ", toggles ", st.patch_shifts, ", tets ", tets0, " -> ", tets_before_derefine, " -> ", md->mesh.n_tets());
    }
}

TEST_CASE("node_arc_patch_shift/a boundary node moves along the boundary only, and stays inside a boundary patch") {
    auto md = octants();
    // the node at the centre of a boundary face: four boundary arcs and one interior arc
    Node n;
    for (std::uint32_t k = 0; k < md->cx.n_nodes() && !n.valid(); ++k)
        if (md->cx.node_halfarcs[k].size() == 5 && md->mesh.is_boundary(md->emb.node_vert(Node{k}))) n = Node{k};
    REQUIRE(n.valid());
    const Vert v = md->emb.node_vert(n);
    Edge along, inward;
    for (const HalfArc h : md->cx.node_halfarcs[n.v]) {
        const Edge e = end_edge(*md, h);
        (md->mesh.is_boundary(e) ? along : inward) = e;
    }
    REQUIRE(along.valid());
    REQUIRE(inward.valid());
    ShiftStats st;
    DirtyVerts dirty;
    CHECK(node_arc_patch_shift(md->mesh, md->emb, n, inward, st, dirty).why == ShiftRefusal::boundary_cell);
    const NodeArcPatchShiftResult r = node_arc_patch_shift(md->mesh, md->emb, n, along, st, dirty);
    REQUIRE_MESSAGE(r.ok(), std::string(to_string(r.why)), " ", r.stage ? r.stage : "");
    CHECK(r.arcs_reconnected == 4);
    CHECK(md->emb.node_vert(n) != v);
    CHECK_FALSE(md->emb.on_arc(v));
    CHECK(md->emb.on_patch(v));  // inside the boundary patch that grew over it
    const std::string x = violations(*md);
    CHECK_MESSAGE(x.empty(), x);
}

TEST_CASE("node_arc_patch_shift/refusals leave the mesh and the embedding as they were") {
    auto md = octants();
    const Node n = centre_node(*md);
    const HalfArc h = md->cx.node_halfarcs[n.v][0];
    const Edge e = end_edge(*md, h);
    ShiftStats st;
    DirtyVerts dirty;
    const std::uint32_t tets = md->mesh.n_tets();
    CHECK(node_arc_patch_shift(md->mesh, md->emb, Node{999}, e, st, dirty).why == ShiftRefusal::bad_id);
    // an edge not at the node
    const Edge far = md->emb.arc_first(Arc{0}) == e ? md->emb.arc_last(Arc{1}) : md->emb.arc_first(Arc{0});
    CHECK(node_arc_patch_shift(md->mesh, md->emb, n, far, st, dirty).why == ShiftRefusal::not_incident);
    // critical (feature, branch) nodes and nodes with a singular arc stay where they are
    md->cx.node_flags[n.v] |= flag_critical;
    CHECK(node_arc_patch_shift(md->mesh, md->emb, n, e, st, dirty).why == ShiftRefusal::fixed_cell);
    md->cx.node_flags[n.v] &= static_cast<std::uint8_t>(~flag_critical);
    const Arc other = md->cx.node_halfarcs[n.v][1].arc();
    md->cx.arc_flags[other.v] |= flag_singular;
    CHECK(node_arc_patch_shift(md->mesh, md->emb, n, e, st, dirty).why == ShiftRefusal::fixed_cell);
    md->cx.arc_flags[other.v] &= static_cast<std::uint8_t>(~flag_singular);
    // a one-edge arc would put the node onto the other node: that is the arc collapse (issue 5)
    auto md1 = octants(1);
    const Node n1 = centre_node(*md1);
    REQUIRE(n1.valid());
    const Edge e1 = end_edge(*md1, md1->cx.node_halfarcs[n1.v][0]);
    CHECK(node_arc_patch_shift(md1->mesh, md1->emb, n1, e1, st, dirty).why == ShiftRefusal::not_supported);
    CHECK(md->mesh.n_tets() == tets);
    CHECK(st.node_shifts == 0);
    CHECK(violations(*md).empty());
    CHECK(violations(*md1).empty());
}

// ---- ARCPATCHSHIFT across a face with two arc edges (Alg. 1 with x = the shared vertex) -----------------

namespace {

/// The fixture vertex at integer position (x, y, z) (the fixtures never move vertices), or invalid.
Vert vert_at(const Model& md, int x, int y, int z) {
    for (std::uint32_t v = 0; v < md.mesh.vert_capacity(); ++v)
        if (md.mesh.alive(Vert{v}) && md.mesh.pos(Vert{v}) == Vec3(x, y, z)) return Vert{v};
    return {};
}

/// The face (a, b, c) as a half-face, or invalid.
HalfFace face_of(const Model& md, Vert a, Vert b, Vert c) {
    const Edge e = md.mesh.find_edge(a, b);
    if (!e.valid()) return {};
    Wheel w;
    w.load(md.mesh, e);
    const int i = w.find(md.mesh, c);
    return i < 0 ? HalfFace{} : w.any(i);
}

/// How many edges of face h are on arc a.
int arc_edges_of(const Model& md, HalfFace h, Arc a) {
    int n = 0;
    for (const auto k : local::face_edge[lf_of(h)]) n += md.emb.arc_of(md.mesh.edge(tet_of(h), k)) == a;
    return n;
}

/// The cross with one quadrant column merged into its neighbour (block 0 = the j = 0 row): the axis arc
/// at x = y = s has 3 patches (both halves of the y = s plane, the x = s plane for y > s).
std::unique_ptr<Model> tee(int s = 2) {
    GridSpec g;
    g.gx = g.gy = g.gz = 2;
    g.s = s;
    g.patch_label = [](int axis, int i, int j, int k) -> std::int64_t {
        return axis * 1000000 + i * 10000 + j * 100 + (axis == 2 ? k : 0);
    };
    g.block_of_cell = [](int i, int j, int) { return static_cast<std::uint32_t>(j == 0 ? 0 : 1 + i); };
    auto md = grid_model(g);
    md->mesh.listener = &md->emb;
    return md;
}

/// Arc of the axis x = y = 2 (s = 2) with `patches` patches.
Arc axis_arc_with(const Model& md, std::size_t patches) {
    for (std::uint32_t a = 0; a < md.cx.n_arcs(); ++a)
        if (md.cx.arc_patches[a].size() == patches && !(md.cx.arc_flags[a] & flag_boundary)) {
            std::vector<Edge> es;
            std::vector<Vert> vs;
            md.emb.arc_path(md.mesh, Arc{a}, es, vs);
            const Vec3 p = md.mesh.pos(vs[1]);
            if (p[0] == 2 && p[1] == 2) return Arc{a};
        }
    return {};
}

/// Bends the axis arc through the block quadrant x, y > 2: one-edge shifts across the block faces
/// ((2,2,1), (2,2,2), (3,3,2)) and ((2,2,2), (2,2,3), (3,3,3)). Afterwards (3,3,2)-(2,2,2)-(3,3,3) is
/// on the arc and the face between them lies in the block: two arc edges, no patch.
void bend_twice(Model& md, Arc a, ShiftStats& st, DirtyVerts& dirty) {
    const Vert p = vert_at(md, 2, 2, 1), q = vert_at(md, 2, 2, 2), r = vert_at(md, 2, 2, 3);
    const Vert x = vert_at(md, 3, 3, 2), z = vert_at(md, 3, 3, 3);
    const ArcPatchShiftResult r1 = arc_patch_shift(md.mesh, md.emb, a, face_of(md, p, q, x), st, dirty);
    REQUIRE_MESSAGE(r1.ok(), std::string(to_string(r1.why)));
    const ArcPatchShiftResult r2 = arc_patch_shift(md.mesh, md.emb, a, face_of(md, q, r, z), st, dirty);
    REQUIRE_MESSAGE(r2.ok(), std::string(to_string(r2.why)));
    const std::string v = violations(md);
    REQUIRE_MESSAGE(v.empty(), v);
}

/// Shifts a across h (two arc edges), then checks the result: the middle vertex off the arc and inside
/// the successor only, the arc one edge shorter, the embedding valid, and valid after de-refinement.
ArcPatchShiftResult shift_two(Model& md, Arc a, HalfFace h, ShiftStats& st, DirtyVerts& dirty) {
    REQUIRE(arc_edges_of(md, h, a) == 2);
    std::vector<Edge> es;
    std::vector<Vert> vs;
    md.emb.arc_path(md.mesh, a, es, vs);
    const std::size_t len = es.size();
    const ArcPatchShiftResult r = arc_patch_shift(md.mesh, md.emb, a, h, st, dirty);
    REQUIRE_MESSAGE(r.ok(), std::string(to_string(r.why)));
    REQUIRE(r.left.valid());
    CHECK_FALSE(md.emb.on_arc(r.left));
    REQUIRE(r.successor.valid());
    md.emb.arc_path(md.mesh, a, es, vs);
    CHECK(es.size() == (r.apex.valid() ? len : len - 1));  // rule III: the split vertex replaces the old one
    std::string v = violations(md);
    CHECK_MESSAGE(v.empty(), v);
    derefine(md.mesh, dirty, st);
    v = violations(md);
    CHECK_MESSAGE(v.empty(), v);
    return r;
}

}  // namespace

TEST_CASE("arc_patch_shift/two arc edges, 4 patches, f in a patch: shifting back over the last successor") {
    auto md = cross();
    const Arc a = axis_arc_with(*md, 4);
    REQUIRE(a.valid());
    const Vert p = vert_at(*md, 2, 2, 1), q = vert_at(*md, 2, 2, 2), x = vert_at(*md, 3, 3, 2);
    ShiftStats st;
    DirtyVerts dirty;
    const ArcPatchShiftResult r1 = arc_patch_shift(md->mesh, md->emb, a, face_of(*md, p, q, x), st, dirty);
    REQUIRE(r1.ok());
    // the arc now runs p-x-q, and the crossed face is in the last successor J1: two arc edges, q0 = J1
    const HalfFace f = face_of(*md, p, q, x);
    REQUIRE(md->emb.patch_of(f) == r1.successor);
    const ArcPatchShiftResult r = shift_two(*md, a, f, st, dirty);
    CHECK(r.left == x);
    CHECK_FALSE(r.apex.valid());
    CHECK(r.swept == 2);  // q0 = J1 loses f; of the other three, J takes f and two are lifted off x
    CHECK(md->emb.arc_of(md->mesh.find_edge(p, q)) == a);
    CHECK(md->emb.patch_of(face_of(*md, p, q, x)) == r.successor);
    CHECK(r.successor != r1.successor);
}

TEST_CASE("arc_patch_shift/two arc edges, 4 patches, f in no patch: the patches at the bend are lifted") {
    auto md = cross();
    const Arc a = axis_arc_with(*md, 4);
    REQUIRE(a.valid());
    ShiftStats st;
    DirtyVerts dirty;
    bend_twice(*md, a, st, dirty);
    const Vert q = vert_at(*md, 2, 2, 2), x = vert_at(*md, 3, 3, 2), z = vert_at(*md, 3, 3, 3);
    const HalfFace f = face_of(*md, x, q, z);
    REQUIRE(f.valid());
    REQUIRE_FALSE(md->emb.patch_of(f).valid());
    const ShiftStats st0 = st;
    const ArcPatchShiftResult r = shift_two(*md, a, f, st, dirty);
    CHECK(r.left == q);
    CHECK(r.swept == 3);  // four patches at the bend: three lifted, J takes f
    // the dome of the patch lifted second on its side holds vertices of the first one's new faces: their
    // spokes are split first (without, the lifted patch would touch the other one)
    CHECK(st.by_rule[0] > st0.by_rule[0]);
    CHECK(md->emb.arc_of(md->mesh.find_edge(x, z)) == a);
    CHECK(md->emb.patch_of(face_of(*md, x, q, z)) == r.successor);
}

TEST_CASE("arc_patch_shift/two arc edges, 3 patches, with and without a patch on f") {
    for (const bool in_patch : {true, false}) {
        CAPTURE(in_patch);
        auto md = tee();
        const Arc a = axis_arc_with(*md, 3);
        REQUIRE(a.valid());
        ShiftStats st;
        DirtyVerts dirty;
        HalfFace f;
        if (in_patch) {
            const Vert p = vert_at(*md, 2, 2, 1), q = vert_at(*md, 2, 2, 2), x = vert_at(*md, 3, 3, 2);
            REQUIRE(arc_patch_shift(md->mesh, md->emb, a, face_of(*md, p, q, x), st, dirty).ok());
            f = face_of(*md, p, q, x);
            REQUIRE(md->emb.patch_of(f).valid());
        } else {
            bend_twice(*md, a, st, dirty);
            f = face_of(*md, vert_at(*md, 3, 3, 2), vert_at(*md, 2, 2, 2), vert_at(*md, 3, 3, 3));
            REQUIRE_FALSE(md->emb.patch_of(f).valid());
        }
        const ArcPatchShiftResult r = shift_two(*md, a, f, st, dirty);
        CHECK(r.swept == (in_patch ? 1 : 2));  // q0 loses f; J takes it; the rest is lifted
    }
}

TEST_CASE("arc_patch_shift/two arc edges on a boundary arc: across the boundary face, J is the boundary patch") {
    auto md = cross();
    flag_boundary_cells(*md);
    ShiftStats st;
    DirtyVerts dirty;
    const BoundaryBend bend = bend_boundary_arc(*md, 3, st, dirty);  // 3: an interior patch at the bend
    REQUIRE(bend.a.valid());
    const HalfFace back = face_of(*md, bend.u, bend.v, bend.r.apex);  // f's apex, or the rule-III vertex in f
    REQUIRE(back.valid());
    REQUIRE_FALSE(md->mesh.opp(back).valid());
    const ArcPatchShiftResult r = shift_two(*md, bend.a, back, st, dirty);
    CHECK(md->cx.is_boundary(r.successor));
    CHECK(r.swept >= 1);  // the interior patch at the bend is lifted
    CHECK(md->emb.arc_of(md->mesh.find_edge(bend.u, bend.v)) == bend.a);
}

TEST_CASE("arc_patch_shift/two arc edges: random bends of the cross, every two-edge face shifted, rule III included") {
    auto md = cross();
    const Arc a = axis_arc_with(*md, 4);
    REQUIRE(a.valid());
    std::mt19937_64 rng(11);
    ShiftStats st;
    DirtyVerts dirty;
    std::vector<Edge> edges;
    std::vector<Vert> verts;
    int two = 0, rule3 = 0;
    for (int i = 0; i < 300; ++i) {
        md->emb.arc_path(md->mesh, a, edges, verts);
        // the faces spanned by consecutive arc edges; sometimes one whose third edge lies on a patch
        std::vector<HalfFace> bends, forbidden;
        for (std::size_t k = 1; k + 1 < verts.size(); ++k) {
            const HalfFace h = face_of(*md, verts[k - 1], verts[k], verts[k + 1]);
            if (!h.valid()) continue;
            bends.push_back(h);
            if (md->emb.on_patch(md->mesh.find_edge(verts[k - 1], verts[k + 1])) && !md->emb.patch_of(h).valid())
                forbidden.push_back(h);
        }
        HalfFace f;
        // NB: not too often: after rule III the arc bends over the sub-face next to the same patch edge,
        // and always choosing it nests 1:3 splits towards that edge until floating point gives out
        if (!forbidden.empty() && rng() % 8 == 0) f = forbidden[rng() % forbidden.size()];
        else if (!bends.empty() && rng() % 2) f = bends[rng() % bends.size()];
        else {
            Wheel w;
            w.load(md->mesh, edges[rng() % edges.size()]);
            f = w.any(static_cast<int>(rng() % static_cast<unsigned>(w.n_faces())));
        }
        const bool is_two = arc_edges_of(*md, f, a) == 2;
        const std::uint32_t tets = md->mesh.n_tets();
        const ArcPatchShiftResult r = arc_patch_shift(md->mesh, md->emb, a, f, st, dirty);
        REQUIRE_MESSAGE(r.why != ShiftRefusal::refinement_failed, "op ", i, std::string(is_two ? " (two arc edges)" : ""), ": ",
                        std::string(r.stage ? r.stage : ""));
        if (!r.ok()) {
            REQUIRE_MESSAGE(md->mesh.n_tets() == tets, "op ", i, " refused (", std::string(to_string(r.why)), ") but changed the mesh");
            continue;
        }
        if (is_two) {
            ++two;
            CHECK_FALSE(md->emb.on_arc(r.left));
            if (r.apex.valid()) ++rule3;
        }
        const std::string v = violations(*md);
        REQUIRE_MESSAGE(v.empty(), "op ", i, std::string(is_two ? " (two arc edges)" : ""), ": ", v);
        if (i % 8 == 7) {
            derefine(md->mesh, dirty, st);
            const std::string x = violations(*md);
            REQUIRE_MESSAGE(x.empty(), "derefine after op ", i, ": ", x);
        }
    }
    MESSAGE(two, " two-edge shifts (", rule3, " with rule III), splits e/f/t ", st.edge_splits, "/", st.face_splits, "/",
            st.tet_splits, ", tets ", md->mesh.n_tets());
    CHECK(two > 20);
    CHECK(rule3 > 0);
}

TEST_CASE("arc_patch_shift/two arc edges: refusals before any change") {
    auto md = cross();
    const Arc a = axis_arc_with(*md, 4);
    ShiftStats st;
    DirtyVerts dirty;
    bend_twice(*md, a, st, dirty);
    const HalfFace f = face_of(*md, vert_at(*md, 3, 3, 2), vert_at(*md, 2, 2, 2), vert_at(*md, 3, 3, 3));
    const std::uint32_t tets = md->mesh.n_tets();
    const std::uint64_t shifts = st.arc_patch_shifts;
    const Patch q = md->cx.arc_patches[a.v][0];
    md->cx.patch_flags[q.v] |= flag_feature;  // a fixed patch at the bend would have to be lifted
    CHECK(arc_patch_shift(md->mesh, md->emb, a, f, st, dirty).why == ShiftRefusal::fixed_cell);
    md->cx.patch_flags[q.v] &= static_cast<std::uint8_t>(~flag_feature);
    md->cx.arc_flags[a.v] |= flag_critical;
    CHECK(arc_patch_shift(md->mesh, md->emb, a, f, st, dirty).why == ShiftRefusal::fixed_cell);
    md->cx.arc_flags[a.v] &= static_cast<std::uint8_t>(~flag_critical);
    CHECK(md->mesh.n_tets() == tets);
    CHECK(st.arc_patch_shifts == shifts);
    CHECK(violations(*md).empty());
}
