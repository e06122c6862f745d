// Embedding (inverse maps, counters, anchors, veto) and check_embedding: every rule fires on a mutation that
// breaks it, and the incremental maintenance through mesh operations stays exact.
#include <doctest/doctest.h>

#include <algorithm>
#include <random>
#include <string>

#include "check/check_embedding.hpp"
#include "check/check_topology.hpp"
#include "embedded_grid.hpp"
#include "mesh/ops.hpp"

using namespace hexc;
using fixtures::grid_model;
using fixtures::GridSpec;

namespace {

std::vector<Violation> all_violations(const Model& md) { return check_embedding(md.mesh, md.emb, {.all = true}); }

bool has_rule(const std::vector<Violation>& v, const std::string& rule) {
    return std::any_of(v.begin(), v.end(), [&](const Violation& x) { return x.rule == rule; });
}

std::string rules(const std::vector<Violation>& v) {
    std::string s;
    for (const auto& x : v) s += x.rule + ": " + x.detail + "\n";
    return s;
}

/// Two blocks side by side (cells x = 0 and x = 1), 2×2×2 fine cubes each.
std::unique_ptr<Model> two_blocks() {
    GridSpec g;
    g.gx = 2;
    g.block_of_cell = [](int i, int, int) { return static_cast<std::uint32_t>(i); };
    return grid_model(g);
}

/// A half-face of an interior patch face (both sides tagged).
HalfFace interior_patch_hf(const Model& md) {
    for (std::uint32_t h = 0; h < 4 * md.mesh.n_tets(); ++h)
        if (md.emb.tags().hf[h] != NONE && md.mesh.opp(HalfFace{h}).valid()) return HalfFace{h};
    return HalfFace{};
}

/// A vertex strictly inside an arc (two arc edges, not a node).
Vert arc_inner_vertex(const Model& md) {
    for (std::uint32_t v = 0; v < md.mesh.n_verts(); ++v)
        if (md.emb.arc_edges_at(Vert{v}) == 2 && !md.emb.node_of(Vert{v}).valid()) return Vert{v};
    return Vert{};
}

}  // namespace

TEST_CASE("embedding/grid fixtures are valid") {
    GridSpec g;
    g.gx = g.gy = g.gz = 2;
    auto md = grid_model(g);  // one block, every coarse boundary face its own patch
    CHECK(check_topology(md->mesh).empty());
    const auto v = all_violations(*md);
    CHECK_MESSAGE(v.empty(), rules(v));
    // 26 boundary coarse vertices, 48 boundary coarse edges, 24 boundary coarse faces, 1 block
    CHECK(md->cx.n_nodes() == 26);
    CHECK(md->cx.n_arcs() == 48);
    CHECK(md->cx.n_patches() == 24);
    CHECK(md->cx.n_blocks() == 1);

    auto two = two_blocks();
    const auto v2 = all_violations(*two);
    CHECK_MESSAGE(v2.empty(), rules(v2));
    CHECK(two->cx.n_blocks() == 2);
    CHECK(two->cx.n_patches() == 11);  // 10 boundary coarse faces + 1 wall
}

TEST_CASE("embedding/counters, cells and forward images") {
    auto md = two_blocks();
    const TetMesh& m = md->mesh;
    const Embedding& emb = md->emb;
    // the vertex at the centre of the wall x = 2 is inside patch, on no arc
    Vert centre;
    for (std::uint32_t v = 0; v < m.n_verts(); ++v)
        if (m.pos(Vert{v}) == Vec3(2, 1, 1)) centre = Vert{v};
    REQUIRE(centre.valid());
    CHECK_FALSE(emb.on_arc(centre));
    CHECK(emb.on_patch(centre));
    CHECK(emb.cell_of(m, centre).dim == 2);
    Vert inner;
    for (std::uint32_t v = 0; v < m.n_verts(); ++v)
        if (m.pos(Vert{v}) == Vec3(1, 1, 1)) inner = Vert{v};
    CHECK(emb.cell_of(m, inner) == CellRef{3, 0});
    // every arc is a path of 2 fine edges (s = 2) between two nodes
    std::vector<Edge> es;
    std::vector<Vert> vs;
    for (std::uint32_t a = 0; a < md->cx.n_arcs(); ++a) {
        REQUIRE(emb.arc_path(m, Arc{a}, es, vs));
        CHECK(es.size() == 2);
        CHECK(vs.front() == emb.node_vert(md->cx.arc_node[a][0]));
        CHECK(vs.back() == emb.node_vert(md->cx.arc_node[a][1]));
    }
    std::vector<HalfFace> hfs;
    emb.patch_halffaces(m, Patch{0}, hfs);
    CHECK(hfs.size() == 8);  // 2×2 fine squares, 2 triangles each
    std::vector<Tet> tets;
    emb.block_tets(m, Block{1}, tets);
    CHECK(tets.size() == 48);  // 8 fine cubes, 6 tets each
}

TEST_CASE("check_embedding/non-ball blocks and patches are caught") {
    SUBCASE("block.connected: one block in two pieces") {
        GridSpec g;
        g.gx = 3;
        g.block_of_cell = [](int i, int, int) { return i == 1 ? 1u : 0u; };
        const auto v = all_violations(*grid_model(g));
        CHECK_MESSAGE(has_rule(v, "block.connected"), rules(v));
    }
    SUBCASE("block.manifold: a shell around a centre block") {
        GridSpec g;
        g.gx = g.gy = g.gz = 3;
        g.s = 1;
        g.block_of_cell = [](int i, int j, int k) { return i == 1 && j == 1 && k == 1 ? 1u : 0u; };
        const auto v = all_violations(*grid_model(g));
        CHECK_MESSAGE(has_rule(v, "block.manifold"), rules(v));
        CHECK_FALSE(has_rule(v, "block.connected"));
    }
    SUBCASE("patch.manifold: an annulus on the top face") {
        GridSpec g;
        g.gx = g.gy = 3;
        g.patch_label = [](int axis, int i, int j, int k) -> std::int64_t {
            if (axis == 2 && k == 1 && !(i == 1 && j == 1)) return -1;  // the ring around the centre face
            return ((std::int64_t{axis} * 1000 + i) * 1000 + j) * 1000 + k;
        };
        const auto v = all_violations(*grid_model(g));
        CHECK_MESSAGE(has_rule(v, "patch.manifold"), rules(v));
        CHECK_FALSE(has_rule(v, "patch.boundary"));
        CHECK_FALSE(has_rule(v, "patch.connected"));
    }
}

TEST_CASE("check_embedding/every rule fires on its mutation") {
    auto md = two_blocks();
    REQUIRE(all_violations(*md).empty());
    TetMesh& m = md->mesh;
    Embedding& emb = md->emb;
    TagChannels& tg = emb.tags();
    auto expect = [&](const char* rule) {
        const auto v = all_violations(*md);
        CHECK_MESSAGE(has_rule(v, rule), std::string(rule), " expected; got:\n", rules(v));
    };

    SUBCASE("emb.size") {
        tg.edge.resize(m.n_edges() - 1);
        expect("emb.size");
    }
    SUBCASE("emb.range") {
        tg.tet[0] = 99;
        expect("emb.range");
    }
    SUBCASE("emb.pair") {
        const HalfFace h = interior_patch_hf(*md);
        tg.hf[h.v] ^= 1u;
        expect("emb.pair");
    }
    SUBCASE("emb.counter") {
        ++emb.vert_arc_edges[0];
        expect("emb.counter");
    }
    SUBCASE("emb.anchor") {
        emb.set_block_anchor(Block{0}, emb.block_anchor(Block{1}));
        expect("emb.anchor");
    }
    SUBCASE("surj.tet") {
        tg.tet[5] = NONE;
        expect("surj.tet");
    }
    SUBCASE("surj.boundary") {
        for (std::uint32_t h = 0; h < 4 * m.n_tets(); ++h)
            if (!m.opp(HalfFace{h}).valid()) {
                tg.hf[h] = NONE;
                break;
            }
        emb.rebuild(m);
        expect("surj.boundary");
    }
    SUBCASE("inj.face") {
        tg.tet[0] = 1;
        expect("inj.face");
    }
    SUBCASE("inj.edge: a third patch face at an edge inside a patch") {
        // an interior face of block 0 at an edge of the wall, tagged like the wall
        const HalfFace w = interior_patch_hf(*md);
        const Tet t = tet_of(w);
        for (int lf = 0; lf < 4; ++lf) {
            const HalfFace h = hf(t, lf);
            if (h == w || tg.hf[h.v] != NONE) continue;
            emb.set_halfpatch(m, h, emb.halfpatch_of(w));
            break;
        }
        emb.rebuild(m);
        expect("inj.edge");
    }
    SUBCASE("inj.vertex: a third arc edge at an arc vertex") {
        const Vert v = arc_inner_vertex(*md);
        std::vector<Tet> star;
        m.vert_star(v, star);
        const int lv = m.local_vert(star[0], v);
        for (int c = 0; c < 4; ++c) {
            const Edge e = m.edge(star[0], local::edge_of[lv][c]);
            if (c == lv || tg.edge[e.v] != NONE) continue;
            tg.edge[e.v] = 0;
            break;
        }
        emb.rebuild(m);
        expect("inj.vertex");
    }
    SUBCASE("node.image") {
        tg.vert[arc_inner_vertex(*md).v] = 0;
        emb.rebuild(m);
        expect("node.image");
    }
    SUBCASE("arc.path: an arc that ends at the wrong node") {
        auto& ends = md->cx.arc_node[3];
        ends[1] = Node{(ends[1].v + 1) % md->cx.n_nodes() == ends[0].v ? (ends[1].v + 2) % md->cx.n_nodes()
                                                                        : (ends[1].v + 1) % md->cx.n_nodes()};
        expect("arc.path");
    }
    SUBCASE("patch.side") {
        const HalfFace h = interior_patch_hf(*md);
        tg.hf[h.v] ^= 1u;
        tg.hf[m.opp(h).v] ^= 1u;
        expect("patch.side");
    }
    SUBCASE("patch.connected: a face of one boundary patch given to another") {
        // patches 0 and 1 are both boundary patches of block 0 (side 0 inside)
        std::vector<HalfFace> hfs;
        emb.patch_halffaces(m, Patch{0}, hfs);
        REQUIRE(md->cx.patch_block[1][0] == md->cx.patch_block[0][0]);
        tg.hf[hfs.back().v] = 2 * 1;
        emb.rebuild(m);
        expect("patch.connected");
    }
    SUBCASE("patch.boundary: a halfarc reversed in a cycle") {
        md->cx.patch_arcs[0][0] = md->cx.patch_arcs[0][0].opp();
        expect("patch.boundary");
    }
    SUBCASE("block.patches") {
        md->cx.block_patches[0].pop_back();
        expect("block.patches");
    }
}

namespace {

/// Random splits and embedding-vetoed collapses on a model; check_topology and check_embedding after each.
void stress(Model& md, std::uint64_t seed, int ops) {
    TetMesh& m = md.mesh;
    m.listener = &md.emb;
    std::mt19937_64 rng(seed);
    auto pick = [&](std::uint32_t n) { return static_cast<std::uint32_t>(rng() % n); };
    auto unit = [&] { return 0.2 + 0.6 * static_cast<double>(rng() >> 11) / 9007199254740992.0; };
    int collapses = 0;
    for (int i = 0; i < ops; ++i) {
        const int op = pick(4);
        std::string what;
        if (op == 0) {
            const Tet t{pick(m.tet_capacity())};
            if (!m.alive(t)) continue;
            const double a = unit(), b = unit(), c = unit(), d = unit(), s = a + b + c + d;
            if (!split_tet(m, t, Eigen::Vector4d(a / s, b / s, c / s, d / s)).ok()) continue;
            what = "split_tet";
        } else if (op == 1) {
            const HalfFace h{pick(4 * m.tet_capacity())};
            if (!m.alive(tet_of(h))) continue;
            const double a = unit(), b = unit(), c = unit(), s = a + b + c;
            if (!split_face(m, h, Eigen::Vector3d(a / s, b / s, c / s)).ok()) continue;
            what = "split_face";
        } else if (op == 2) {
            const Edge e{pick(m.edge_capacity())};
            if (!m.alive(e) || !split_edge(m, e, unit()).ok()) continue;
            what = "split_edge";
        } else {
            const Edge e{pick(m.edge_capacity())};
            if (!m.alive(e)) continue;
            if (!collapse_edge(m, e, m.edge_v(e, pick(2))).ok()) continue;
            what = "collapse_edge";
            ++collapses;
        }
        const auto tv = check_topology(m);
        REQUIRE_MESSAGE(tv.empty(), "op ", i, " ", what, ": ", first_violation(tv));
        const auto ev = check_embedding(m, md.emb);
        REQUIRE_MESSAGE(ev.empty(), "op ", i, " ", what, ": ", first_violation(ev));
    }
    MESSAGE("seed ", seed, ": ", collapses, " collapses of ", ops, " attempts, ", m.n_tets(), " tets");
    CHECK(collapses > 0);
    m.listener = nullptr;
}

}  // namespace

TEST_CASE("embedding/incremental maintenance through splits and vetoed collapses") {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        auto md = two_blocks();
        stress(*md, seed, 600);
    }
    GridSpec g;
    g.gx = 2;
    g.gy = 2;
    g.s = 1;  // coarse: most vertices are nodes or on arcs, so the veto is busy
    g.block_of_cell = [](int i, int j, int) { return static_cast<std::uint32_t>(i + 2 * j); };
    auto md = grid_model(g);
    REQUIRE(all_violations(*md).empty());
    stress(*md, 7, 800);
}
