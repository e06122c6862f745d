/// engine/build: the complex rebuilt from a tet mesh, its charts (with transitions) and its walls.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "build/build_complex.hpp"
#include "check/check_embedding.hpp"
#include "check/check_tmesh.hpp"
#include "check/check_topology.hpp"
#include "core/str.hpp"
#include "grid_fixture.hpp"
#include "io/build_model.hpp"
#include "io/hexex.hpp"
#include "mesh/ops.hpp"
#include "param/charts.hpp"
#include "param/singular.hpp"
#include "test_files.hpp"

namespace fs = std::filesystem;
using namespace hexc;
using namespace hexc::test_files;
using fixtures::Grid;
using fixtures::kuhn_grid;
using fixtures::plane_faces;

namespace {

std::unique_ptr<Model> build(const Grid& g, const std::vector<HalfFace>& walls, BuildInput in = {}) {
    in.walls = walls;
    return build_complex(g.mesh, in);
}

Vec3 dir_vec(Dir d) {
    Vec3 v = Vec3::Zero();
    v[axis(d)] = negative(d) ? -1 : 1;
    return v;
}

/// Both checkers and the orientation conventions of complex.hpp, from the mesh's side: halfpatch 0's
/// half-faces lie in tets of block 0, and their XYZ normal (identity charts) is dir[0] x dir[1].
void check_model(const Model& md, bool identity_charts = true) {
    CHECK(first_violation(check_tmesh(md.cx)) == "");
    CHECK(first_violation(check_embedding(md.mesh, md.emb)) == "");
    std::vector<HalfFace> hfs;
    for (std::uint32_t p = 0; p < md.cx.n_patches(); ++p) {
        CAPTURE(p);
        const auto& dir = md.cx.patch_side_dir[p];
        const Vec3 n = dir_vec(dir[0]).cross(dir_vec(dir[1]));
        md.emb.patch_halffaces(md.mesh, Patch{p}, hfs);
        REQUIRE_FALSE(hfs.empty());
        for (const HalfFace h : hfs) {
            CHECK(md.emb.block_of(tet_of(h)) == md.cx.patch_block[p][0]);
            if (!identity_charts) continue;
            const auto v = md.mesh.hf_verts(h);
            const Vec3 fn = (md.mesh.pos(v[1]) - md.mesh.pos(v[0])).cross(md.mesh.pos(v[2]) - md.mesh.pos(v[0]));
            CHECK(fn.dot(n) > 0);
        }
        if (md.cx.is_boundary(Patch{p})) CHECK_FALSE(md.cx.patch_block[p][1].valid());
    }
}

std::size_t count_flag(const std::vector<std::uint8_t>& f, std::uint8_t flag) {
    return static_cast<std::size_t>(std::count_if(f.begin(), f.end(), [&](std::uint8_t x) { return x & flag; }));
}

/// Number of arcs on each of patch p's sides, sorted.
std::vector<std::size_t> side_sizes(const Complex& c, Patch p) {
    std::vector<std::size_t> s;
    for (int k = 0; k < 4; ++k) s.push_back(c.patch_side(p, k).size());
    std::sort(s.begin(), s.end());
    return s;
}

Node node_at(const Model& md, const Grid& g, int i, int j, int l) { return md.emb.node_of(g.vert(i, j, l)); }

Arc arc_at(const Model& md, const Grid& g, std::array<int, 3> a, std::array<int, 3> b) {
    const Edge e = md.mesh.find_edge(g.vert(a[0], a[1], a[2]), g.vert(b[0], b[1], b[2]));
    REQUIRE(e.valid());
    return md.emb.arc_of(e);
}

bool same_complex(const Complex& a, const Complex& b) {
    return a.node_flags == b.node_flags && a.arc_node == b.arc_node && a.arc_flags == b.arc_flags &&
           a.arc_param_length == b.arc_param_length && a.patch_arcs == b.patch_arcs && a.patch_block == b.patch_block &&
           a.patch_side_begin == b.patch_side_begin && a.patch_side_dir == b.patch_side_dir &&
           a.patch_flags == b.patch_flags && a.block_patches == b.block_patches && a.block_flags == b.block_flags &&
           std::equal(a.block_frame.begin(), a.block_frame.end(), b.block_frame.begin(), b.block_frame.end(),
                      [](const BlockFrame& x, const BlockFrame& y) {
                          return x.corner == y.corner && x.edge_arcs == y.edge_arcs && x.side_patches == y.side_patches &&
                                 x.side_arcs == y.side_arcs && x.side_nodes == y.side_nodes && x.edge_nodes == y.edge_nodes;
                      });
}

/// The numbering rules of build_complex.hpp, checked from the embedding.
void check_numbering(const Model& md) {
    for (std::uint32_t n = 1; n < md.cx.n_nodes(); ++n) CHECK(md.emb.node_vert(Node{n - 1}) < md.emb.node_vert(Node{n}));
    std::vector<Edge> edges;
    std::vector<Vert> verts;
    Edge prev_min;
    for (std::uint32_t a = 0; a < md.cx.n_arcs(); ++a) {
        REQUIRE(md.emb.arc_path(md.mesh, Arc{a}, edges, verts));
        const auto it = std::min_element(edges.begin(), edges.end());
        if (a > 0) CHECK(prev_min < *it);
        prev_min = *it;
        const auto i = static_cast<std::size_t>(it - edges.begin());
        CHECK(verts[i] == md.mesh.edge_v(*it, 0));  // halfarc 0 runs along its smallest edge
    }
    for (std::uint32_t b = 1; b < md.cx.n_blocks(); ++b)
        CHECK(md.emb.block_anchor(Block{b - 1}) < md.emb.block_anchor(Block{b}));  // anchor = smallest tet
    for (std::uint32_t p = 0; p < md.cx.n_patches(); ++p) {
        if (p > 0) CHECK(md.cx.patch_block[p - 1][0] <= md.cx.patch_block[p][0]);
        if (md.cx.patch_block[p][1].valid()) CHECK(md.cx.patch_block[p][0] < md.cx.patch_block[p][1]);
    }
}

/// Walls of the T-junction configuration on a 4 x 4 x 2 grid: x = 2 everywhere, y = 2 only for x < 2.
std::vector<HalfFace> t_walls(const Grid& g) {
    return fixtures::concat(plane_faces(g.mesh, 0, 2.0), plane_faces(g.mesh, 1, 2.0, [](const Vec3& c) { return c.x() < 2; }));
}

}  // namespace

TEST_CASE("build/one block: 8 nodes, 12 arcs, 6 patches, conforming frame") {
    const Grid g = kuhn_grid(3, 2, 2);
    const auto md = build(g, {});
    const Complex& c = md->cx;
    CHECK(c.n_nodes() == 8);
    CHECK(c.n_arcs() == 12);
    CHECK(c.n_patches() == 6);
    CHECK(c.n_blocks() == 1);
    check_model(*md);
    check_numbering(*md);
    CHECK(count_flag(c.node_flags, flag_boundary) == 8);
    CHECK(count_flag(c.arc_flags, flag_boundary) == 12);
    CHECK(count_flag(c.patch_flags, flag_boundary) == 6);
    CHECK(c.block_flags[0] == flag_boundary);
    CHECK(count_flag(c.arc_flags, flag_singular | flag_feature) == 0);
    const BlockFrame& f = c.block_frame[0];
    for (int cn = 0; cn < 8; ++cn) CHECK(f.corner[cn] == node_at(*md, g, cn & 1 ? 3 : 0, cn & 2 ? 2 : 0, cn & 4 ? 2 : 0));
    for (int i = 0; i < 12; ++i) {
        CAPTURE(i);
        REQUIRE(f.edge_arcs[i].size() == 1);
        CHECK(c.arc_param_length[f.edge_arcs[i][0].arc().v] == (i < 4 ? 3.0 : 2.0));
        CHECK(f.edge_nodes[i].empty());
    }
    for (int s = 0; s < 6; ++s) {
        CHECK(f.side_patches[s].size() == 1);
        CHECK(f.side_arcs[s].empty());
        CHECK(f.side_nodes[s].empty());
    }
    for (std::uint32_t p = 0; p < 6; ++p) {
        CHECK(c.patch_arcs[p].size() == 4);
        CHECK(c.patch_block[p] == std::array<Block, 2>{Block{0}, Block{}});
    }
    CHECK(c.block_patches[0].size() == 6);
    CHECK(md->mesh.listener == &md->emb);
}

TEST_CASE("build/two blocks across one wall") {
    const Grid g = kuhn_grid(4, 2, 2);
    const auto md = build(g, plane_faces(g.mesh, 0, 2.0));
    const Complex& c = md->cx;
    CHECK(c.n_nodes() == 12);
    CHECK(c.n_arcs() == 20);
    CHECK(c.n_patches() == 11);
    CHECK(c.n_blocks() == 2);
    check_model(*md);
    check_numbering(*md);
    CHECK(count_flag(c.patch_flags, flag_boundary) == 10);
    CHECK(count_flag(c.arc_flags, flag_boundary) == 20);  // every arc lies on the boundary
    CHECK(md->emb.block_of(Tet{0}) == Block{0});            // block 0 is x < 2 (it holds tet 0)
    // the interior patch: between blocks 0 and 1, halfpatch 0's normal +U (out of block 0)
    std::vector<Patch> interior;
    for (std::uint32_t p = 0; p < c.n_patches(); ++p)
        if (!c.is_boundary(Patch{p})) interior.push_back(Patch{p});
    REQUIRE(interior.size() == 1);
    const Patch w = interior[0];
    CHECK(c.patch_block[w.v] == std::array<Block, 2>{Block{0}, Block{1}});
    CHECK(c.block_frame[0].side_patches[static_cast<int>(Dir::pu)] == std::vector<Patch>{w});
    CHECK(c.block_frame[1].side_patches[static_cast<int>(Dir::mu)] == std::vector<Patch>{w});
    const auto& d = c.patch_side_dir[w.v];
    CHECK(dir_vec(d[0]).cross(dir_vec(d[1])) == dir_vec(Dir::pu));
    CHECK(std::count(c.block_patches[0].begin(), c.block_patches[0].end(), HalfPatch(w, 0)) == 1);
    CHECK(std::count(c.block_patches[1].begin(), c.block_patches[1].end(), HalfPatch(w, 1)) == 1);
    // both blocks share the 4 nodes of the wall; the wall's corner arcs are block edges of both
    CHECK(c.block_frame[0].corner[1] == c.block_frame[1].corner[0]);
    CHECK(c.block_frame[0].corner[7] == c.block_frame[1].corner[6]);
}

TEST_CASE("build/T-junction: a wall ending on another") {
    const Grid g = kuhn_grid(4, 4, 2);
    const auto md = build(g, t_walls(g));
    const Complex& c = md->cx;
    CHECK(c.n_nodes() == 16);
    CHECK(c.n_arcs() == 28);
    CHECK(c.n_patches() == 16);
    CHECK(c.n_blocks() == 3);
    check_model(*md);
    check_numbering(*md);
    CHECK(count_flag(c.node_flags, flag_boundary) == 16);
    CHECK(count_flag(c.arc_flags, flag_boundary) == 27);
    CHECK(count_flag(c.patch_flags, flag_boundary) == 13);
    // blocks by smallest tet: A = x<2,y<2 (cube 0), C = x>2 (cube 2), B = x<2,y>2 (cube 8)
    const Block A{0}, C{1}, B{2};
    CHECK(md->emb.block_of(Tet{0}) == A);
    CHECK(md->emb.block_of(Tet{12}) == C);
    CHECK(md->emb.block_of(Tet{6 * 8}) == B);
    // the T-arc: vertical at (2,2), interior, inside C's -U side; its nodes are T-nodes on C's block edges
    const Arc t_arc = arc_at(*md, g, {2, 2, 0}, {2, 2, 1});
    REQUIRE(t_arc.valid());
    CHECK((c.arc_flags[t_arc.v] & flag_boundary) == 0);
    CHECK(c.arc_node[t_arc.v] == std::array<Node, 2>{node_at(*md, g, 2, 2, 0), node_at(*md, g, 2, 2, 2)});
    CHECK(c.arc_param_length[t_arc.v] == 2.0);
    CHECK(md->emb.arc_edges_at(g.vert(2, 2, 0)) == 4);
    const BlockFrame& fc = c.block_frame[C.v];
    const int mu = static_cast<int>(Dir::mu);
    CHECK(fc.side_patches[mu].size() == 2);
    CHECK(fc.side_arcs[mu] == std::vector<Arc>{t_arc});
    CHECK(fc.side_nodes[mu].empty());
    const int e_low = block_edge_index(1, false, false), e_high = block_edge_index(1, false, true);
    CHECK(fc.edge_nodes[e_low] == std::vector<Node>{node_at(*md, g, 2, 2, 0)});
    CHECK(fc.edge_nodes[e_high] == std::vector<Node>{node_at(*md, g, 2, 2, 2)});
    REQUIRE(fc.edge_arcs[e_low].size() == 2);
    CHECK(c.halfarc_from(fc.edge_arcs[e_low][0]) == node_at(*md, g, 2, 0, 0));
    CHECK(c.halfarc_to(fc.edge_arcs[e_low][0]) == node_at(*md, g, 2, 2, 0));
    for (int i = 0; i < 12; ++i)
        if (i != e_low && i != e_high) CHECK(fc.edge_arcs[i].size() == 1);
    // A and B are conforming blocks: one patch per side, one arc per edge, no T-junctions
    for (const Block b : {A, B}) {
        const BlockFrame& f = c.block_frame[b.v];
        for (int i = 0; i < 12; ++i) CHECK(f.edge_arcs[i].size() == 1);
        for (int s = 0; s < 6; ++s) {
            CHECK(f.side_patches[s].size() == 1);
            CHECK(f.side_arcs[s].empty());
        }
    }
    // patches: C's bottom and top have 5 arcs (a T-node on one side), the others 4
    for (const Dir d : {Dir::mw, Dir::pw}) {
        REQUIRE(fc.side_patches[static_cast<int>(d)].size() == 1);
        const Patch p = fc.side_patches[static_cast<int>(d)][0];
        CHECK(c.patch_arcs[p.v].size() == 5);
        CHECK(side_sizes(c, p) == std::vector<std::size_t>{1, 1, 1, 2});
    }
    std::size_t four = 0;
    for (std::uint32_t p = 0; p < c.n_patches(); ++p) four += c.patch_arcs[p].size() == 4;
    CHECK(four == 14);
    // interior patches: side 0 faces the lower block; halfpatch 0's normal points out of it
    std::map<std::array<Block, 2>, Dir> normal;
    for (std::uint32_t p = 0; p < c.n_patches(); ++p) {
        if (c.is_boundary(Patch{p})) continue;
        const auto& d = c.patch_side_dir[p];
        const Vec3 n = dir_vec(d[0]).cross(dir_vec(d[1]));
        for (int s = 0; s < 6; ++s)
            if (dir_vec(static_cast<Dir>(s)) == n) normal[c.patch_block[p]] = static_cast<Dir>(s);
    }
    CHECK(normal == std::map<std::array<Block, 2>, Dir>{{{A, C}, Dir::pu}, {{A, B}, Dir::pv}, {{C, B}, Dir::mu}});
    // deterministic: a second build gives the same complex, cell for cell
    const auto again = build(g, t_walls(g));
    CHECK(same_complex(c, again->cx));
}

TEST_CASE("build/annulus cut into four blocks (pinwheel, genus 1)") {
    // 3 x 3 x 1 cubes without the middle one; four walls make four 2 x 1 boxes around the hole.
    const Grid g = kuhn_grid(3, 3, 1, [](int i, int j, int) { return !(i == 1 && j == 1); });
    auto walls = plane_faces(g.mesh, 0, 2.0, [](const Vec3& c) { return c.y() < 1; });
    walls = fixtures::concat(walls, plane_faces(g.mesh, 1, 2.0, [](const Vec3& c) { return c.x() > 2; }));
    walls = fixtures::concat(walls, plane_faces(g.mesh, 0, 1.0, [](const Vec3& c) { return c.y() > 2; }));
    walls = fixtures::concat(walls, plane_faces(g.mesh, 1, 1.0, [](const Vec3& c) { return c.x() < 1; }));
    const auto md = build(g, walls);
    const Complex& c = md->cx;
    CHECK(c.n_blocks() == 4);
    check_model(*md);
    check_numbering(*md);
    const auto euler = static_cast<int>(c.n_nodes()) - static_cast<int>(c.n_arcs()) + static_cast<int>(c.n_patches()) -
                       static_cast<int>(c.n_blocks());
    CHECK(euler == 0);
    std::size_t t_arcs = 0;
    for (const BlockFrame& f : c.block_frame)
        for (const auto& s : f.side_arcs) t_arcs += s.size();
    CHECK(t_arcs == 4);  // each wall ends on the next block's side: one T-arc per wall
}

TEST_CASE("build/feature marks: flags, and feature vertices become nodes") {
    const Grid g = kuhn_grid(2, 2, 2);
    std::vector<HalfFace> faces;
    for (int a = 0; a < 3; ++a)
        for (const double x : {0.0, 2.0}) faces = fixtures::concat(faces, plane_faces(g.mesh, a, x));
    std::vector<Edge> edges;
    for (std::uint32_t e = 0; e < g.mesh.n_edges(); ++e) {
        const Vec3 d = g.mesh.pos(g.mesh.edge_v(Edge{e}, 1)) - g.mesh.pos(g.mesh.edge_v(Edge{e}, 0));
        const Vec3 p = g.mesh.pos(g.mesh.edge_v(Edge{e}, 0));
        int on = 0;
        for (int k = 0; k < 3; ++k) on += d[k] == 0 && (p[k] == 0 || p[k] == 2);
        if (on == 2) edges.push_back(Edge{e});  // the 12 box edges, 2 mesh edges each
    }
    REQUIRE(edges.size() == 24);
    const std::vector<Vert> verts{g.vert(0, 0, 0), g.vert(1, 0, 0)};  // a corner and an edge midpoint
    BuildInput in;
    in.feature_faces = faces;
    in.feature_edges = edges;
    in.feature_verts = verts;
    const auto md = build(g, {}, in);
    const Complex& c = md->cx;
    CHECK(c.n_nodes() == 9);  // the midpoint splits its arc
    CHECK(c.n_arcs() == 13);
    check_model(*md);
    CHECK(count_flag(c.node_flags, flag_feature) == 9);  // the midpoint, and the 8 corners: 3 feature edges each (derived)
    CHECK(count_flag(c.arc_flags, flag_feature) == 13);
    CHECK(count_flag(c.patch_flags, flag_feature) == 6);
    CHECK(md->feature_edges.size() == 24);
    CHECK(c.patch_arcs[c.block_frame[0].side_patches[static_cast<int>(Dir::mv)][0].v].size() == 5);

    SUBCASE("a feature edge off the arcs") {
        std::vector<Edge> bad{md->mesh.find_edge(g.vert(1, 1, 1), g.vert(2, 2, 2))};
        REQUIRE(bad[0].valid());
        BuildInput in2;
        in2.feature_edges = bad;
        CHECK_THROWS_WITH_AS(build(g, {}, in2), doctest::Contains("is not on an arc"), BuildError);
    }
    SUBCASE("half a box edge marked: its inner end has one feature edge, so it becomes a feature node") {
        const std::vector<Edge> half{edges.front()};
        BuildInput in2;
        in2.feature_edges = half;
        const auto md2 = build(g, {}, in2);
        check_model(*md2);
        CHECK(md2->cx.n_nodes() == 9);  // the arc is cut where the feature curve ends
        CHECK(md2->cx.n_arcs() == 13);
        CHECK(count_flag(md2->cx.arc_flags, flag_feature) == 1);
        CHECK(count_flag(md2->cx.node_flags, flag_feature) == 2);  // both ends of the curve
    }
}

TEST_CASE("build/errors name the element and the rule") {
    SUBCASE("a dangling wall (ends inside the block)") {
        const Grid g = kuhn_grid(4, 4, 2);
        const auto walls = plane_faces(g.mesh, 1, 2.0, [](const Vec3& c) { return c.x() < 2; });
        CHECK_THROWS_WITH_AS(build(g, walls), doctest::Contains("on exactly one wall face (a wall ends inside a block: dangling wall)"),
                             BuildError);
    }
    SUBCASE("an L-shaped block is not a cuboid") {
        const Grid g = kuhn_grid(4, 4, 1);
        const auto walls = fixtures::concat(plane_faces(g.mesh, 0, 2.0, [](const Vec3& c) { return c.y() < 2; }),
                                            plane_faces(g.mesh, 1, 2.0, [](const Vec3& c) { return c.x() < 2; }));
        CHECK_THROWS_WITH_AS(build(g, walls), doctest::Contains("block 1: wall tet"), BuildError);
        CHECK_THROWS_WITH_AS(build(g, walls), doctest::Contains("(the block is not a cuboid)"), BuildError);
    }
    SUBCASE("an annulus without walls is not a cuboid") {
        const Grid g = kuhn_grid(3, 3, 1, [](int i, int j, int) { return !(i == 1 && j == 1); });
        CHECK_THROWS_WITH_AS(build(g, {}), doctest::Contains("the block is not a cuboid"), BuildError);
    }
    SUBCASE("a block touching itself through a wall (self-adjacent)") {
        const Grid g = kuhn_grid(3, 3, 1, [](int i, int j, int) { return !(i == 1 && j == 1); });
        const auto walls = plane_faces(g.mesh, 0, 1.0, [](const Vec3& c) { return c.y() < 1; });
        CHECK_THROWS_WITH_AS(build(g, walls), doctest::Contains("block 0 on both sides"), BuildError);
        CHECK_THROWS_WITH_AS(build(g, walls), doctest::Contains("with the same block chart on both"), BuildError);
    }
    SUBCASE("charts that no cube transition relates") {
        Grid g = kuhn_grid(2, 2, 2);
        Tet inner;
        for (std::uint32_t t = 0; t < g.mesh.n_tets() && !inner.valid(); ++t)
            for (int i = 0; i < 4; ++i)
                if (g.mesh.vert(Tet{t}, i) == g.vert(1, 1, 1)) inner = Tet{t};
        g.mesh.tet_uvw[4 * inner.v + g.mesh.local_vert(inner, g.vert(1, 1, 1))] += Vec3(0.01, 0.02, 0.03);
        CHECK_THROWS_WITH_AS(build(g, {}), doctest::Contains("no cube rotation + translation relates them exactly"), BuildError);
    }
    SUBCASE("an inverted chart") {
        Grid g = kuhn_grid(1, 1, 1);
        std::swap(g.mesh.tet_uvw[4 * 3 + 1], g.mesh.tet_uvw[4 * 3 + 2]);
        CHECK_THROWS_WITH_AS(build(g, {}), doctest::Contains("tet 3: its chart is inverted"), BuildError);
    }
    SUBCASE("a wall face that is not a mesh face") {
        const Grid g = kuhn_grid(2, 2, 2);
        const std::vector<std::array<Vert, 3>> tri{{g.vert(0, 0, 0), g.vert(1, 0, 0), g.vert(2, 2, 2)}};
        BuildInput in;
        in.wall_triangles = tri;
        const std::string msg = str("wall face 0 (vertices 0 1 ", g.vert(2, 2, 2).v, ") is not a mesh face");
        CHECK_THROWS_WITH_AS(build(g, {}, in), doctest::Contains(msg.c_str()), BuildError);
    }
    SUBCASE("a wall half-face of no live tet") {
        const Grid g = kuhn_grid(1, 1, 1);
        CHECK_THROWS_WITH_AS(build(g, {HalfFace{400}}), doctest::Contains("wall 0: half-face 400 is not a half-face"), BuildError);
    }
}

TEST_CASE("build/walls given as triangles equal walls given as half-faces") {
    const Grid g = kuhn_grid(4, 4, 2);
    const auto walls = t_walls(g);
    std::vector<std::array<Vert, 3>> tris;
    for (const HalfFace h : walls) {
        auto v = g.mesh.hf_verts(h);
        std::swap(v[0], v[1]);  // orientation is ignored
        tris.push_back(v);
    }
    BuildInput in;
    in.wall_triangles = tris;
    const auto a = build(g, walls), b = build(g, {}, in);
    CHECK(same_complex(a->cx, b->cx));
}

TEST_CASE("build/a refined, partly de-refined mesh (dead ids, free lists) builds the same complex") {
    Grid g = kuhn_grid(4, 2, 2);
    std::vector<std::array<Vert, 3>> tris;
    for (const HalfFace h : plane_faces(g.mesh, 0, 2.0)) tris.push_back(g.mesh.hf_verts(h));
    std::vector<Vert> added;
    const std::uint32_t n0 = g.mesh.n_tets();
    for (std::uint32_t t = 0; t < n0; t += 3) {
        const auto r = split_tet(g.mesh, Tet{t}, Eigen::Vector4d(0.25, 0.25, 0.25, 0.25));
        REQUIRE(r.ok());
        added.push_back(r.v);
    }
    for (std::size_t i = 0; i < added.size(); i += 2) REQUIRE(remove_vertex(g.mesh, added[i]).ok());
    REQUIRE(g.mesh.n_tets() != g.mesh.tet_capacity());  // dead slots remain
    REQUIRE(first_violation(check_topology(g.mesh)) == "");
    BuildInput in;
    in.wall_triangles = tris;
    const auto md = build(g, {}, in);
    CHECK(md->cx.n_nodes() == 12);
    CHECK(md->cx.n_arcs() == 20);
    CHECK(md->cx.n_patches() == 11);
    CHECK(md->cx.n_blocks() == 2);
    check_model(*md);
    check_numbering(*md);
}

// ---------------------------------------------------------------------------------------------------
// Charts with transitions
// ---------------------------------------------------------------------------------------------------

namespace {

/// n/d, canonical (mpq_class(n, d) is not, and GMP compares only canonical rationals correctly).
mpq_class ratio(long n, long d) {
    mpq_class x(n, d);
    x.canonicalize();
    return x;
}

/// A rational chart change per unit cube of a grid: rotation (i + 3j + 5l) mod 24 and a shift in thirds
/// and sevenths (no double holds it), so every face between cubes with different ids has a transition.
Transition cube_transition(int i, int j, int l) {
    return {static_cast<RotId>((i + 3 * j + 5 * l) % 24), {ratio(i, 3), ratio(-j, 7), mpq_class(l + 1)}};
}

/// The cube (i, j, l) of a Kuhn-grid tet: the lowest corner of its box.
std::array<int, 3> cube_of(const TetMesh& m, Tet t) {
    Vec3 lo = m.pos(m.vert(t, 0));
    for (int i = 1; i < 4; ++i) lo = lo.cwiseMin(m.pos(m.vert(t, i)));
    return {static_cast<int>(lo.x()), static_cast<int>(lo.y()), static_cast<int>(lo.z())};
}

/// Maps each tet's chart by tr(t), exactly; tet_uvw gets the rounded values. Returns the exact charts.
std::vector<Vec3Q> remap_charts(TetMesh& m, const std::function<Transition(Tet)>& tr) {
    std::vector<Vec3Q> exact = exact_charts(m);
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t)
        for (int i = 0; i < 4; ++i) {
            exact[4 * t + i] = map_point(tr(Tet{t}), exact[4 * t + i]);
            m.tet_uvw[4 * t + i] = round_to_double(exact[4 * t + i]);
        }
    return exact;
}

/// Cycle `c` rotated to start at its least element (cycles equal up to their start compare equal).
std::vector<HalfArc> canonical_cycle(std::vector<HalfArc> c) {
    std::rotate(c.begin(), std::min_element(c.begin(), c.end()), c.end());
    return c;
}

}  // namespace

TEST_CASE("build/transitions: every cube in its own rotated, shifted chart gives the same complex") {
    const Grid g = kuhn_grid(4, 4, 2);
    const auto walls = t_walls(g);
    const auto plain = build(g, walls);
    TetMesh mesh = g.mesh;
    const std::vector<Vec3Q> exact = remap_charts(mesh, [&](Tet t) {
        const auto c = cube_of(g.mesh, t);
        return cube_transition(c[0], c[1], c[2]);
    });
    BuildInput in;
    in.walls = walls;
    in.exact_uvw = exact;
    std::vector<Vec3Q> block_uvw;
    const auto md = build_complex(mesh, in, {.block_uvw = &block_uvw});
    const Complex &a = plain->cx, &c = md->cx;
    check_model(*md, false);
    check_numbering(*md);
    // the same cells, numbered alike, with the same flags and incidences
    REQUIRE(c.n_blocks() == a.n_blocks());
    REQUIRE(c.n_patches() == a.n_patches());
    CHECK(c.arc_node == a.arc_node);
    CHECK(c.arc_flags == a.arc_flags);
    CHECK(c.node_flags == a.node_flags);
    CHECK(c.patch_block == a.patch_block);
    CHECK(c.patch_flags == a.patch_flags);
    CHECK(c.block_patches == a.block_patches);
    for (std::uint32_t p = 0; p < c.n_patches(); ++p)
        CHECK(canonical_cycle(c.patch_arcs[p]) == canonical_cycle(a.patch_arcs[p]));
    CHECK(md->emb.tags().tet == plain->emb.tags().tet);
    CHECK(md->emb.tags().hf == plain->emb.tags().hf);
    CHECK(md->emb.tags().edge == plain->emb.tags().edge);
    CHECK(md->emb.tags().vert == plain->emb.tags().vert);
    // each block lives in its smallest tet's chart: the block chart of every tet is that cube's map of XYZ
    std::vector<Transition> block_tr;
    for (std::uint32_t b = 0; b < c.n_blocks(); ++b) {
        const auto s = cube_of(g.mesh, md->emb.block_anchor(Block{b}));
        block_tr.push_back(cube_transition(s[0], s[1], s[2]));
    }
    for (std::uint32_t t = 0; t < md->mesh.tet_capacity(); ++t)
        for (int i = 0; i < 4; ++i) {
            const Vec3& x = md->mesh.pos(md->mesh.vert(Tet{t}, i));
            const Vec3Q want = map_point(block_tr[md->emb.block_of(Tet{t}).v], {x[0], x[1], x[2]});
            CHECK(block_uvw[4 * t + i] == want);
            CHECK(md->mesh.tet_uvw[4 * t + i] == round_to_double(want));
        }
    // an interior patch's rotation maps block 0's frame to block 1's
    std::size_t rotated = 0;
    for (std::uint32_t p = 0; p < c.n_patches(); ++p) {
        const auto& pb = c.patch_block[p];
        if (!pb[1].valid()) {
            CHECK(c.patch_rotation[p] == kRotIdentity);
            continue;
        }
        CHECK(c.patch_rotation[p] == rot_chain(rot_inverse(block_tr[pb[0].v].rot), block_tr[pb[1].v].rot));
        rotated += c.patch_rotation[p] != kRotIdentity;
    }
    CHECK(rotated > 0);
}

TEST_CASE("build/transitions: a quarter turn across a wall, and check_tmesh follows the patch rotation") {
    Grid g = kuhn_grid(4, 2, 1);
    const Transition turn{rot_id({{1, 0, 2}, {-1, 1, 1}}), {0, 0, 5}};  // (u, v, w) -> (-v, u, w + 5)
    const std::vector<Vec3Q> exact = remap_charts(g.mesh, [&](Tet t) { return cube_of(g.mesh, t)[0] >= 2 ? turn : Transition{}; });
    BuildInput in;
    in.exact_uvw = exact;
    SUBCASE("with the wall: two blocks in two charts") {
        const auto walls = plane_faces(g.mesh, 0, 2.0);
        in.walls = walls;
        auto md = build_complex(g.mesh, in);
        Complex& c = md->cx;
        CHECK(c.n_blocks() == 2);
        CHECK(c.n_patches() == 11);
        check_model(*md, false);
        std::vector<Patch> interior;
        for (std::uint32_t p = 0; p < c.n_patches(); ++p)
            if (!c.is_boundary(Patch{p})) interior.push_back(Patch{p});
        REQUIRE(interior.size() == 1);
        const Patch w = interior[0];
        CHECK(c.patch_rotation[w.v] == turn.rot);
        CHECK(rotate(turn.rot, Dir::pu) == Dir::pv);
        // block 1 (x > 2) sees the wall on its -U side in its own chart: rotated, that is -V
        CHECK(c.block_frame[1].side_patches[static_cast<int>(Dir::mv)] == std::vector<Patch>{w});
        CHECK(md->mesh.tet_uvw == g.mesh.tet_uvw);  // each block is in its seed's chart already
        c.patch_rotation[w.v] = kRotIdentity;      // the checker reads the rotation: without it, directions clash
        CHECK(first_violation(check_tmesh(c)) != "");
        c.patch_rotation[w.v] = 24;
        CHECK(first_violation(check_tmesh(c)).find("patch.block") != std::string::npos);
    }
    SUBCASE("without the wall: one block, re-expressed in one chart") {
        auto md = build_complex(g.mesh, in);
        CHECK(md->cx.n_blocks() == 1);
        check_model(*md);  // the block chart is tet 0's: the identity, so XYZ orientations apply
        for (std::uint32_t t = 0; t < md->mesh.n_tets(); ++t)
            for (int i = 0; i < 4; ++i) CHECK(md->mesh.tet_uvw[4 * t + i] == md->mesh.pos(md->mesh.vert(Tet{t}, i)));
    }
}

TEST_CASE("build/singular arcs: valence 3 and 5 at the centre of a ring of blocks") {
    for (const int k : {3, 4, 5}) {
        CAPTURE(k);
        fixtures::SectorRing r = fixtures::sector_ring(k, 2, 2);
        const auto walls = fixtures::seam_faces(r);
        const std::vector<Vec3Q> exact = remap_charts(r.mesh, [&](Tet t) {
            const int i = r.tet_sector[t.v];
            return Transition{static_cast<RotId>(5 * i % 24), {ratio(i, 3), 0, ratio(1, 7)}};
        });
        BuildInput in;
        in.walls = walls;
        in.exact_uvw = exact;
        const auto md = build_complex(r.mesh, in);
        const Complex& c = md->cx;
        CHECK(c.n_blocks() == static_cast<std::uint32_t>(k));
        CHECK(c.n_patches() == static_cast<std::uint32_t>(5 * k));
        CHECK(c.n_arcs() == static_cast<std::uint32_t>(8 * k + 1));
        CHECK(c.n_nodes() == static_cast<std::uint32_t>(4 * k + 2));
        check_model(*md, false);
        check_numbering(*md);
        const Arc centre = md->emb.arc_of(md->mesh.find_edge(Vert{0}, Vert{1}));
        REQUIRE(centre.valid());
        CHECK(md->emb.arc_of(md->mesh.find_edge(Vert{1}, Vert{2})) == centre);
        const bool singular = k != 4;
        CHECK(count_flag(c.arc_flags, flag_singular) == (singular ? 1u : 0u));
        CHECK(((c.arc_flags[centre.v] & flag_singular) != 0) == singular);
        CHECK(((c.arc_flags[centre.v] & flag_critical) != 0) == singular);
        for (const Node n : c.arc_node[centre.v]) CHECK(((c.node_flags[n.v] & flag_critical) != 0) == singular);
        std::size_t rotated = 0;
        for (std::uint32_t p = 0; p < c.n_patches(); ++p) rotated += c.patch_rotation[p] != kRotIdentity;
        CHECK(rotated == static_cast<std::size_t>(k));  // each seam, between differently turned charts
    }
}

TEST_CASE("build/singular arcs: a singular curve through a feature surface makes a critical node") {
    // the valence-3 ring cut at height 1 by a feature wall: the centre curve crosses it at vertex 1
    fixtures::SectorRing r = fixtures::sector_ring(3, 2, 2);
    std::vector<HalfFace> mid;
    for (std::uint32_t h = 0; h < 4 * r.mesh.tet_capacity(); ++h) {
        const HalfFace x{h};
        if (!r.mesh.opp(x).valid() || r.mesh.opp(x).v < h) continue;
        const auto v = r.mesh.hf_verts(x);
        if (std::all_of(v.begin(), v.end(), [&](Vert u) { return r.mesh.pos(u).z() == 1.0; })) mid.push_back(x);
    }
    const auto walls = fixtures::concat(fixtures::seam_faces(r), mid);
    BuildInput in;
    in.walls = walls;
    in.feature_faces = mid;
    const auto md = build_complex(r.mesh, in);
    const Complex& c = md->cx;
    CHECK(c.n_blocks() == 6);
    check_model(*md, false);
    const Node crossing = md->emb.node_of(Vert{1});
    REQUIRE(crossing.valid());
    int singular = 0;
    for (const HalfArc h : c.node_halfarcs[crossing.v]) singular += (c.arc_flags[h.arc().v] & flag_singular) != 0;
    CHECK(singular == 2);  // not a branch point: the curve goes straight through
    CHECK((c.node_flags[crossing.v] & flag_feature) == 0);
    CHECK((c.node_flags[crossing.v] & flag_critical) != 0);  // but it leaves the feature surface there
}

TEST_CASE("build/transitions: refused configurations say why") {
    SUBCASE("a singular edge inside a block") {
        const fixtures::SectorRing r = fixtures::sector_ring(3, 2, 1);
        CHECK_THROWS_WITH_AS(build_complex(r.mesh, {}), doctest::Contains("a singular edge (valence 3) on no wall: it lies inside a block"),
                             BuildError);
    }
    SUBCASE("a toroidal block: the chart turns by 90° around the hole") {
        const fixtures::SectorRing r = fixtures::sector_ring(3, 2, 1, true);
        CHECK_THROWS_WITH_AS(build_complex(r.mesh, {}), doctest::Contains("toroidal block 0: its chart does not close up"), BuildError);
        CHECK_THROWS_WITH_AS(build_complex(r.mesh, {}), doctest::Contains("cannot be split by iso-surfaces"), BuildError);
    }
    SUBCASE("the doubles of rational charts: no exact transition") {
        Grid g = kuhn_grid(4, 2, 1);
        (void)remap_charts(g.mesh, [&](Tet t) { return cube_of(g.mesh, t)[0] >= 2 ? cube_transition(1, 1, 1) : Transition{}; });
        CHECK_THROWS_WITH_AS(build(g, plane_faces(g.mesh, 0, 2.0)), doctest::Contains("no cube rotation + translation relates them exactly"),
                             BuildError);
    }
}

TEST_CASE("build/MC3D samples: every one builds into a valid complex, or names the unsupported block") {
    const fs::path root = data_root() / "mc3d-samples";
    std::vector<fs::path> files = files_under(root, ".hexex");
    if (files.empty()) {
        MESSAGE(str("no MC3D samples under ", root.string(), " (set HEXCOLLAPSE_DATA); skipping"));
        return;
    }
    // smallest first, so the first verdict comes fast
    std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
        return std::pair(fs::file_size(a), a) < std::pair(fs::file_size(b), b);
    });
    std::size_t built = 0, unsupported = 0;
    for (const auto& f : files) {
        const std::string name = f.filename().string();
        CAPTURE(name);
        io::HexexModel hm = io::read_hexex(f);
        REQUIRE(hm.has_exact());
        const FaceTransitions tr = face_transitions(hm.mesh, hm.exact_uvw);
        const SingularEdges sing = find_singular_edges(hm.mesh, hm.exact_uvw, tr);
        const std::string head = str(name, ": ", hm.mesh.n_tets(), " tets, ", hm.walls.size(), " walls, ", tr.n_faces(),
                                     " transition faces, singular edges: ", sing.interior, " interior (", sing.valence3,
                                     " valence 3, ", sing.valence5, " valence 5), boundary ", sing.boundary_90, " at 90°, ",
                                     sing.boundary_270, " at 270°");
        try {
            const auto md = io::build_model(hm);  // charts moved in
            const Complex& c = md->cx;
            std::size_t rotated = 0, t_arcs = 0, t_nodes = 0;
            for (std::uint32_t p = 0; p < c.n_patches(); ++p) rotated += c.patch_rotation[p] != kRotIdentity;
            std::set<Node> tn;
            for (const BlockFrame& fr : c.block_frame) {
                for (const auto& x : fr.side_arcs) t_arcs += x.size();
                for (const auto& x : fr.side_nodes) tn.insert(x.begin(), x.end());
                for (const auto& x : fr.edge_nodes) tn.insert(x.begin(), x.end());
            }
            t_nodes = tn.size();
            MESSAGE(str(head, "; built |B| ", c.n_blocks(), " |P| ", c.n_patches(), " |A| ", c.n_arcs(), " |N| ", c.n_nodes(),
                        ", singular arcs ", count_flag(c.arc_flags, flag_singular), ", T-nodes ", t_nodes, ", T-arcs ",
                        t_arcs, ", rotated patches ", rotated, ", critical N/A/P ", count_flag(c.node_flags, flag_critical), "/",
                        count_flag(c.arc_flags, flag_critical), "/", count_flag(c.patch_flags, flag_critical), ", feature A ",
                        count_flag(c.arc_flags, flag_feature)));
            check_model(*md, false);
            if (name == "s01c_cube_MC.hexex") {  // REFERENCE-NOTES 1.4: 1 block, 8 nodes, 12 arcs, 6 patches
                CHECK(c.n_blocks() == 1);
                CHECK(c.n_nodes() == 8);
                CHECK(c.n_arcs() == 12);
                CHECK(c.n_patches() == 6);
            }
            ++built;
        } catch (const BuildError& e) {
            MESSAGE(str(head, "; ", e.what()));
            CHECK(std::string(e.what()).find("not supported yet") != std::string::npos);
            ++unsupported;
        }
    }
    CHECK(built + unsupported == files.size());
}
