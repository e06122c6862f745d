/// engine/build/split_blocks and the feature consistency rules of engine/build: toroidal and
/// self-adjacent blocks cut by exact iso-surfaces (the ring generator, engine/synth/ring.hpp), and the
/// derived feature edges and vertices on small hand-made grids.
#include <doctest/doctest.h>

#include <algorithm>
#include <set>
#include <string>
#include <vector>

#include "build/build_complex.hpp"
#include "build/split_blocks.hpp"
#include "cli_run.hpp"
#include "check/check_embedding.hpp"
#include "check/check_tmesh.hpp"
#include "check/check_topology.hpp"
#include "core/str.hpp"
#include "grid_fixture.hpp"
#include "io/build_model.hpp"
#include "io/hexex.hpp"
#include "param/charts.hpp"
#include "param/rotation.hpp"
#include "test_files.hpp"
#include "synth/ring.hpp"

using namespace hexc;

namespace {

void check_valid(const Model& md) {
    CHECK(first_violation(check_tmesh(md.cx)) == "");
    CHECK(first_violation(check_embedding(md.mesh, md.emb)) == "");
}

void check_counts(const Complex& c, std::uint32_t b, std::uint32_t p, std::uint32_t a, std::uint32_t n) {
    CHECK(c.n_blocks() == b);
    CHECK(c.n_patches() == p);
    CHECK(c.n_arcs() == a);
    CHECK(c.n_nodes() == n);
}

/// The ring as arrays: every tet in the block, each in its own chart (a developed chart of the torus:
/// v runs 0..sectors, the seam at angle 0).
SeamlessArrays ring_arrays(const synth::RingModel& r) {
    SeamlessArrays a;
    const TetMesh& m = r.mesh;
    for (std::uint32_t v = 0; v < m.n_verts(); ++v) a.pos.push_back(m.pos(Vert{v}));
    for (std::uint32_t t = 0; t < m.n_tets(); ++t) {
        std::array<std::uint32_t, 4> q{};
        for (int i = 0; i < 4; ++i) {
            q[i] = m.vert(Tet{t}, i).v;
            const Vec3& x = m.tet_uvw[4 * t + i];
            a.uvw.push_back({mpq_class(x[0]), mpq_class(x[1]), mpq_class(x[2])});
        }
        a.tets.push_back(q);
        a.in_block.push_back(1);
    }
    for (const HalfFace h : r.walls) {
        const auto v = m.hf_verts(h);
        a.walls.push_back({v[0].v, v[1].v, v[2].v});
    }
    return a;
}

BuildInput features_only(std::span<const HalfFace> ff) {
    BuildInput in;
    in.feature_faces = ff;
    return in;
}

}  // namespace

TEST_CASE("split/ring: the toroidal block is cut twice, into 2 blocks") {
    const synth::RingModel r = synth::ring_model({});
    CHECK(r.mesh.n_tets() == 12 * 2 * 2 * 6);
    BuildInput in;
    in.walls = r.walls;
    CHECK_THROWS_WITH_AS(build_complex(r.mesh, in, {.split_blocks = false}), doctest::Contains("toroidal block 0: its chart does not close up"),
                         BuildError);
    BuildStats st;
    const auto md = build_complex(r.mesh, in, {.stats = &st});
    check_counts(md->cx, 2, 10, 16, 8);  // N - A + P - B = 0: a solid torus
    check_valid(*md);
    CHECK(st.toroidal_splits == 1);
    CHECK(st.self_adjacent_splits == 1);  // the torus cut once touches itself across the cut
    CHECK(st.edges_split == 0);           // both planes pass through vertex layers
    CHECK(st.walls_added == 2 * 8);       // 2 planes x 2 x 2 cell faces x 2 triangles
    REQUIRE(st.splits.size() == 2);
    CHECK(st.splits[0].find("v = 0 mod 12") != std::string::npos);
    CHECK(st.splits[1].find("v = 6,") != std::string::npos);  // the middle of the cut-open block
    CHECK(md->mesh.n_tets() == r.mesh.n_tets());
}

TEST_CASE("split/ring with a cylinder wall: two toroidal blocks, each cut twice") {
    const synth::RingModel r = synth::ring_model({});
    std::vector<HalfFace> walls = r.walls;
    for (std::uint32_t h = 0; h < 4 * r.mesh.n_tets(); ++h) {  // the interior faces at radial index 1
        const HalfFace x{h};
        if (!r.mesh.opp(x).valid() || r.mesh.opp(x).v < h) continue;
        const auto v = r.mesh.hf_verts(x);
        if (std::all_of(v.begin(), v.end(), [](Vert u) { return u.v / (3 * 12) == 1; })) walls.push_back(x);
    }
    BuildInput in;
    in.walls = walls;
    BuildStats st;
    const auto md = build_complex(r.mesh, in, {.stats = &st});
    CHECK(st.toroidal_splits == 2);
    CHECK(st.self_adjacent_splits == 2);
    check_counts(md->cx, 4, 18, 26, 12);  // both blocks cut at v = 0 and v = 6: no T-junctions
    check_valid(*md);
}

TEST_CASE("split/ring: a self-adjacent block (one wall across the ring) is cut once") {
    synth::RingOptions o;
    o.self_adjacent = true;
    o.sectors = 8;
    const synth::RingModel r = synth::ring_model(o);
    BuildInput in;
    in.walls = r.walls;
    CHECK_THROWS_WITH_AS(build_complex(r.mesh, in, {.split_blocks = false}), doctest::Contains("block 0 on both sides"), BuildError);
    BuildStats st;
    const auto md = build_complex(r.mesh, in, {.stats = &st});
    check_counts(md->cx, 2, 10, 16, 8);
    check_valid(*md);
    CHECK(st.toroidal_splits == 0);
    CHECK(st.self_adjacent_splits == 1);
    CHECK(st.edges_split == 0);
    CHECK(st.walls_added == 8);
    REQUIRE(st.splits.size() == 1);
    CHECK(st.splits[0].find("v = 4,") != std::string::npos);
}

namespace {

/// The ring built with its walls, splitting on; the three checkers must pass.
std::unique_ptr<Model> build_ring(const synth::RingModel& r, BuildStats& st) {
    BuildInput in;
    in.walls = r.walls;
    auto md = build_complex(r.mesh, in, {.stats = &st});
    CHECK(first_violation(check_topology(md->mesh)) == "");
    check_valid(*md);
    return md;
}

/// Quarter turns about V of rotation r, folded to 0..2 (a turn and its inverse alike); -1 if r moves V.
int turns_about_v(RotId r) {
    const int q = rot_quarter_turns(r, 1, false);
    return q < 0 ? -1 : std::min(q, 4 - q);
}

/// The cuts a build made, "toroidal self-adjacent vertex-only edges-split walls-added" (one string, so a
/// failure prints both sides whole).
std::string cuts(const BuildStats& st) {
    return str(st.toroidal_splits, ' ', st.self_adjacent_splits, ' ', st.vertex_contact_splits, ' ', st.edges_split, ' ',
               st.walls_added);
}

}  // namespace

TEST_CASE("split/ring with a screw seam: the holonomy turns about the loop axis, the block is cut twice") {
    for (const std::uint32_t q : {1u, 2u, 3u}) {
        CAPTURE(q);
        const synth::RingModel r = synth::ring_model({.twist = q});
        // the input: the 8 seam faces (2 x 2 cells, 2 triangles each) carry q quarter turns about v plus the period
        const FaceTransitions tr = face_transitions(r.mesh, exact_charts(r.mesh));
        REQUIRE(tr.n_faces() == 8);
        for (const HalfFace h : tr.faces()) {
            CHECK(turns_about_v(tr.at(h).rot) == std::min(q, 4 - q));
            CHECK(abs(tr.at(h).shift[1]) == 12);
        }
        BuildInput in;
        in.walls = r.walls;
        CHECK_THROWS_WITH_AS(build_complex(r.mesh, in, {.split_blocks = false}),
                             doctest::Contains("toroidal block 0: its chart does not close up"), BuildError);
        BuildStats st;
        const auto md = build_ring(r, st);
        // one lap, as the untwisted ring: cut at the seam, then across the cut-open block's middle, each
        // cut through the cross-section's 2 x 2 cells x 2 triangles
        CHECK(cuts(st) == "1 1 0 0 16");
        check_counts(md->cx, 2, 10, 16, 8);
        // the turn survives as the rotation of the patch at the seam; the one at v = 6 is the identity
        int rotated = 0;
        for (std::uint32_t p = 0; p < md->cx.n_patches(); ++p)
            if (md->cx.patch_rotation[p] != kRotIdentity) {
                ++rotated;
                CHECK(turns_about_v(md->cx.patch_rotation[p]) == std::min(q, 4 - q));
            }
        CHECK(rotated == 1);
    }
}

TEST_CASE("split/blocks touching themselves along an arc or at a node only are cut between the two parts") {
    // Cross walls cut the 2 x 2 cross-section into quadrant tubes and the wall at angle 0 ends each tube
    // there; the seam's turn sends a tube's end to another quadrant's place. A quarter turn ends tube A
    // beside its start in the adjacent quadrant (they share the radial edge from the centre line: an
    // arc), a half turn in the opposite quadrant (they share the centre vertex: a node); no wall face
    // has a tube on both sides. Each tube is cut once, in its middle (v = 6), into two half laps: 8
    // blocks, the 2 x 2 x 2 grid of the cross-section's cells and two half rings (N - A + P - B = 0).
    for (const std::uint32_t q : {1u, 2u}) {
        CAPTURE(q);
        const synth::RingModel r = synth::ring_model({.self_adjacent = true, .twist = q, .cross_walls = true});
        BuildInput in;
        in.walls = r.walls;
        CHECK_THROWS_WITH_AS(build_complex(r.mesh, in, {.split_blocks = false}), doctest::Contains("(the block touches itself at the vertex)"),
                             BuildError);
        BuildStats st;
        const auto md = build_ring(r, st);
        CHECK(cuts(st) == "0 4 4 0 8");  // 4 cuts x one cell of the cross-section x 2 triangles
        REQUIRE(st.splits.size() == 4);
        for (const std::string& line : st.splits) {
            CHECK(line.find("(touching itself at vertices only): v = 6,") != std::string::npos);
        }
        check_counts(md->cx, 8, 32, 42, 18);
    }
}

TEST_CASE("split/a screw ring with cross walls: tubes of several laps, cut until none touches itself") {
    // Without the wall at angle 0 the quadrant tubes join round the seam: a half turn makes 2 tubes of 2
    // laps (each toroidal, period 24), a quarter turn one tube of 4 laps (period 48) touching itself across
    // the cross walls. A piece of a lap or more touches itself (across a cross wall, along the centre line
    // or at its end's edge or vertex), so the cuts go on to half laps: the same 8 blocks as above, from 8
    // cut surfaces in all (a solid torus cut by k discs is k pieces).
    struct Case {
        std::uint32_t q, toroidal, self_adjacent;
        const char* period;
    };
    for (const Case& k : {Case{2, 2, 6, "mod 24"}, Case{1, 1, 7, "mod 48"}, Case{3, 1, 7, "mod 48"}}) {
        CAPTURE(k.q);
        BuildStats st;
        const auto md = build_ring(synth::ring_model({.twist = k.q, .cross_walls = true}), st);
        CHECK(st.toroidal_splits == k.toroidal);
        CHECK(st.self_adjacent_splits == k.self_adjacent);
        CHECK(st.edges_split == 0);
        REQUIRE(!st.splits.empty());
        CHECK(st.splits[0].find(k.period) != std::string::npos);
        // half turn: the two-lap tubes are cut at the seam and across their middle; each one-lap piece then
        // touches itself only at the centre vertex (its end is in the opposite quadrant)
        if (k.q == 2) CHECK(st.vertex_contact_splits == 4);
        check_counts(md->cx, 8, 32, 42, 18);
    }
}

TEST_CASE("split/a torus shell: one block with two loops, cut along both") {
    // The block is T^2 x I: one cut per loop axis (w mod 6 across the whole shell, 2 x 12 cells x 2
    // triangles; v mod 12, 2 x 6 x 2), then across the middle of each: w = 3 (48 faces) splits the block in
    // two, and each half still touches itself across the v cut (2 x 12 faces). 4 blocks, each with an
    // inner and an outer side: P = 8 + 8, A = 4 radial + 16 circles' halves, N = 8 (N - A + P - B = 0).
    const synth::RingModel r = synth::ring_model({.layers = 6, .shell = true});
    CHECK(r.mesh.n_tets() == 12 * 2 * 6 * 6);
    BuildStats st;
    const auto md = build_ring(r, st);
    CHECK(cuts(st) == "2 3 0 0 144");
    check_counts(md->cx, 4, 16, 20, 8);
}

TEST_CASE("split/a ring whose loop turns in the chart: refused without its concave edges' walls, built with them") {
    // k sectors of 90° round a hole (grid_fixture.hpp): the chart turns by (4 - k)·90° round the loop, no
    // axis is fixed and translated, so no family of iso-planes of one axis survives the loop: refused.
    // The hole has k concave (270°) edges; a motorcycle from each, one wall piece extending a hole face
    // (chart plane s = 1, t >= 1 of each sector), cuts the ring into k boxes, each of 3 cells, which the
    // builder takes as they are: k blocks, a solid torus (N - A + P - B = 0).
    for (const int k : {3, 5}) {
        CAPTURE(k);
        const fixtures::SectorRing r = fixtures::sector_ring(k, 2, 1, true);
        CHECK_THROWS_WITH_AS(build_complex(r.mesh, {}), doctest::Contains("cannot be split by iso-surfaces"), BuildError);
        std::vector<HalfFace> walls;
        const TetMesh& m = r.mesh;
        for (std::uint32_t h = 0; h < 4 * m.n_tets(); ++h) {
            const HalfFace x{h};
            if (!m.opp(x).valid() || m.opp(x).v < h) continue;
            const auto& fv = local::face_vert[h % 4];
            if (std::all_of(fv.begin(), fv.end(), [&](int i) {
                    const Vec3& p = m.tet_uvw[4 * (h / 4) + i];
                    return p[0] == 1 && p[1] >= 1;
                }))
                walls.push_back(x);
        }
        CHECK(walls.size() == 2 * static_cast<std::size_t>(k));  // one cell face, 2 triangles, per sector
        BuildInput in;
        in.walls = walls;
        BuildStats st;
        const auto md = build_complex(r.mesh, in, {.stats = &st});
        CHECK(st.splits.empty());
        const Complex& c = md->cx;
        CHECK(c.n_blocks() == static_cast<std::uint32_t>(k));
        CHECK(static_cast<int>(c.n_nodes()) - static_cast<int>(c.n_arcs()) + static_cast<int>(c.n_patches()) -
                  static_cast<int>(c.n_blocks()) == 0);
        CHECK(first_violation(check_topology(md->mesh)) == "");
        check_valid(*md);
    }
}

TEST_CASE("split/ring variants: every sector count, cross-section, twist and wall option builds valid") {
    // A finished piece is shorter than a lap (else it touches itself at its ends), so a tube of m laps
    // takes at least m + 1 pieces. Where every cut's admissible interval is a whole lap or two (one-lap
    // tubes; the half turn's two-lap tubes, cut at the seam, then in the middle) the cuts fall at the
    // middles: 2 blocks without cross walls, 8 with them. The 4-lap tube (odd twist, no wall at angle 0)
    // is cut also across cross walls, between laps, so its pieces vary with the sector count: at least 5.
    // Always a solid torus.
    for (const std::uint32_t sectors : {6u, 7u, 9u})
        for (const std::uint32_t n : {2u, 4u})
            for (std::uint32_t q = 0; q < 4; ++q)
                for (const bool cross : {false, true})
                    for (const bool self : {false, true}) {
                        CAPTURE(sectors);
                        CAPTURE(n);
                        CAPTURE(q);
                        CAPTURE(cross);
                        CAPTURE(self);
                        const synth::RingModel r = synth::ring_model(
                            {.sectors = sectors, .radial = n, .layers = n, .self_adjacent = self, .twist = q, .cross_walls = cross});
                        BuildStats st;
                        const auto md = build_ring(r, st);
                        const Complex& c = md->cx;
                        if (cross && q % 2 == 1 && !self) CHECK(c.n_blocks() >= 5u);
                        else CHECK(c.n_blocks() == (cross ? 8u : 2u));
                        CHECK(static_cast<int>(c.n_nodes() + c.n_patches()) - static_cast<int>(c.n_arcs() + c.n_blocks()) == 0);
                    }
}

TEST_CASE("split/ring options: the screw and the cross walls need a square, even cross-section") {
    CHECK_THROWS_AS((void)synth::ring_model({.radial = 2, .layers = 3, .twist = 1}), std::invalid_argument);
    CHECK_THROWS_AS((void)synth::ring_model({.twist = 4}), std::invalid_argument);
    CHECK_THROWS_AS((void)synth::ring_model({.radial = 3, .layers = 3, .cross_walls = true}), std::invalid_argument);
    CHECK_THROWS_AS((void)synth::ring_model({.r0 = 0.1, .r1 = 2.0, .twist = 2}), std::invalid_argument);  // corners reach the axis
    CHECK_THROWS_AS((void)synth::ring_model({.layers = 4, .shell = true}), std::invalid_argument);
    // generate --shape ring with the new options, then info: the cuts say what touched itself
    test_files::TempDir d;
    const std::string model = (d.path / "ring.hexex").string();
    std::string out, err;
    REQUIRE(test_files::run({"generate", "--shape", "ring", "--twist", "2", "--cross-walls", "--self-adjacent", "-o", model}, out, err) == 0);
    CHECK(out.find("twisted by 2 quarter turns, cross walls") != std::string::npos);
    REQUIRE(test_files::run({"info", model}, out, err) == 0);
    CHECK(out.find("split          0 toroidal, 4 self-adjacent (0 edges split, 8 wall faces added)") != std::string::npos);
    CHECK(out.find("(touching itself at vertices only): v = 6") != std::string::npos);
    CHECK(out.find("|B| 8  |P| 32  |A| 42  |N| 18") != std::string::npos);
    CHECK(out.find("check_tmesh     valid") != std::string::npos);
    CHECK(test_files::run({"generate", "--shape", "ring", "--twist", "4", "-o", model}, out, err) == 2);
}

TEST_CASE("split/an iso-value between vertex layers splits the crossed edges exactly") {
    const synth::RingModel r = synth::ring_model({});
    SeamlessArrays a = ring_arrays(r);
    const SplitPlan plan{1, 0, 0, 12};
    CHECK(choose_iso_value(a, plan) == 0);  // on a vertex layer: no edge crossed
    // the edges crossing v = 1/2: those joining sector line 0 to sector line 1 (vertex id / (layers+1) % sectors)
    std::set<std::pair<std::uint32_t, std::uint32_t>> crossing;
    auto sector = [](std::uint32_t v) { return v / 3 % 12; };
    for (std::uint32_t e = 0; e < r.mesh.n_edges(); ++e) {
        const std::uint32_t x = r.mesh.edge_v(Edge{e}, 0).v, y = r.mesh.edge_v(Edge{e}, 1).v;
        if (std::set<std::uint32_t>{sector(x), sector(y)} == std::set<std::uint32_t>{0, 1}) crossing.insert({x, y});
    }
    // Kuhn edges run along 0/1 vectors: (i, 0, k) -> (i + a, 1, k + c), a, c in {0, 1}: 9 + 6 + 6 + 4
    CHECK(crossing.size() == 25);
    const std::uint32_t nv = r.mesh.n_verts();
    const SplitResult res = split_at_iso_value(a, plan, mpq_class(1, 2));
    CHECK(res.iso == mpq_class(1, 2));
    CHECK(res.edges_split == crossing.size());
    CHECK(a.pos.size() == nv + crossing.size());
    CHECK(res.walls_added > 0);
    for (std::size_t t = 0; t < a.tets.size(); ++t)
        for (int i = 0; i < 4; ++i)
            if (a.tets[t][i] >= nv) CHECK(a.uvw[4 * t + i][1] == mpq_class(1, 2));  // exact, in every tet's chart
    // rebuilt: the block is now cut at v = 1/2 and touches itself there; one more cut makes 2 blocks
    std::vector<Vec3> d;
    for (const Vec3Q& x : a.uvw) d.push_back(Vec3(x[0].get_d(), x[1].get_d(), x[2].get_d()));
    TetMesh m = TetMesh::from_arrays(a.pos, a.tets, d);
    std::vector<std::array<Vert, 3>> walls;
    for (const auto& w : a.walls) walls.push_back({Vert{w[0]}, Vert{w[1]}, Vert{w[2]}});
    BuildInput in;
    in.wall_triangles = walls;
    BuildStats st;
    const auto md = build_complex(std::move(m), a.uvw, in, {.stats = &st});
    check_counts(md->cx, 2, 10, 16, 8);
    check_valid(*md);
    CHECK(st.self_adjacent_splits == 1);
    CHECK(st.toroidal_splits == 0);
}

namespace {

/// The ids of md's feature edges as sorted vertex pairs of the grid.
std::size_t n_feature_verts_at(const Model& md, const std::vector<Vert>& vs) {
    std::size_t n = 0;
    for (const Vert v : vs) n += std::count(md.feature_verts.begin(), md.feature_verts.end(), v);
    return n;
}

}  // namespace

TEST_CASE("features/consistency: derived feature edges and vertices") {
    using fixtures::kuhn_grid;
    using fixtures::plane_faces;
    SUBCASE("the rim of a feature side: edges on one feature face, corners where the rim turns") {
        const fixtures::Grid g = kuhn_grid(2, 2, 2);
        const auto ff = plane_faces(g.mesh, 0, 0.0);
        BuildStats st;
        const auto md = build_complex(g.mesh, features_only(ff), {.stats = &st});
        check_valid(*md);
        CHECK(st.derived_feature_edges == 8);  // 4 block edges of 2 mesh edges
        CHECK(st.derived_feature_verts == 4);  // the side's corners; the rim's midpoints continue straight
        CHECK(md->feature_edges.size() == 8);
        CHECK(n_feature_verts_at(*md, {g.vert(0, 0, 0), g.vert(0, 2, 0), g.vert(0, 0, 2), g.vert(0, 2, 2)}) == 4);
        CHECK(n_feature_verts_at(*md, {g.vert(0, 1, 0), g.vert(0, 0, 1)}) == 0);
        std::uint32_t feature_arcs = 0;
        for (const auto f : md->cx.arc_flags) feature_arcs += (f & flag_feature) != 0;
        CHECK(feature_arcs == 4);
    }
    SUBCASE("two feature sides: their common edge has two feature faces with different normal axes") {
        const fixtures::Grid g = kuhn_grid(2, 2, 2);
        const auto ff = fixtures::concat(plane_faces(g.mesh, 0, 0.0), plane_faces(g.mesh, 1, 0.0));
        BuildStats st;
        const auto md = build_complex(g.mesh, features_only(ff), {.stats = &st});
        check_valid(*md);
        CHECK(st.derived_feature_edges == 14);  // 7 block edges: 6 rim edges (one feature face) + the crease
        CHECK(st.derived_feature_verts == 6);
        CHECK(md->mesh.find_edge(g.vert(0, 0, 0), g.vert(0, 0, 1)).valid());
        CHECK(std::count(md->feature_edges.begin(), md->feature_edges.end(), md->mesh.find_edge(g.vert(0, 0, 0), g.vert(0, 0, 1))) == 1);
    }
    SUBCASE("a feature curve piercing a feature surface makes a feature vertex; without the surface it does not") {
        const fixtures::Grid g = kuhn_grid(2, 2, 2);
        const auto walls = fixtures::concat(fixtures::concat(plane_faces(g.mesh, 0, 1.0), plane_faces(g.mesh, 1, 1.0)),
                                            plane_faces(g.mesh, 2, 1.0));
        const std::vector<Edge> curve{g.mesh.find_edge(g.vert(1, 1, 0), g.vert(1, 1, 1)),
                                      g.mesh.find_edge(g.vert(1, 1, 1), g.vert(1, 1, 2))};
        const auto surface = plane_faces(g.mesh, 2, 1.0);
        const Vert centre = g.vert(1, 1, 1);
        for (const bool with_surface : {true, false}) {
            CAPTURE(with_surface);
            BuildInput in;
            in.walls = walls;
            in.feature_edges = curve;
            if (with_surface) in.feature_faces = surface;
            const auto md = build_complex(g.mesh, in);
            check_valid(*md);
            CHECK(n_feature_verts_at(*md, {centre}) == (with_surface ? 1u : 0u));
            CHECK(n_feature_verts_at(*md, {g.vert(1, 1, 0), g.vert(1, 1, 2)}) == 2);  // curve ends: one feature edge
            const Node n = md->emb.node_of(centre);
            REQUIRE(n.valid());
            CHECK(((md->cx.node_flags[n.v] & flag_feature) != 0) == with_surface);
        }
    }
}

TEST_CASE("features/consistency: a straight feature curve crossing two concave boundary edges makes a feature vertex") {
    // a 3 x 3 x 2 grid round a 1 x 1 hole, cut into 16 cuboid blocks by the planes x, y = 1, 2 and z = 1;
    // the hole's vertical edges are concave (270°, singular in the reference's sense), none a feature edge
    const fixtures::Grid g = fixtures::kuhn_grid(3, 3, 2, [](int i, int j, int) { return !(i == 1 && j == 1); });
    std::vector<HalfFace> walls;
    for (const double x : {1.0, 2.0})
        for (int a = 0; a < 2; ++a) walls = fixtures::concat(walls, fixtures::plane_faces(g.mesh, a, x));
    walls = fixtures::concat(walls, fixtures::plane_faces(g.mesh, 2, 1.0));
    auto edge = [&](Vert a, Vert b) { return g.mesh.find_edge(a, b); };
    // curve A along x at y = 1, z = 1 through the hole corner (1, 1, 1); curve B along x at y = 0 through
    // the regular (1, 0, 1): both straight, no feature faces
    const std::vector<Edge> curves{edge(g.vert(0, 1, 1), g.vert(1, 1, 1)), edge(g.vert(1, 1, 1), g.vert(2, 1, 1)),
                                   edge(g.vert(0, 0, 1), g.vert(1, 0, 1)), edge(g.vert(1, 0, 1), g.vert(2, 0, 1))};
    for (const Edge e : curves) REQUIRE(e.valid());
    BuildInput in;
    in.walls = walls;
    in.feature_edges = curves;
    const auto md = build_complex(g.mesh, in);
    check_valid(*md);
    CHECK(md->cx.n_blocks() == 16);
    CHECK(n_feature_verts_at(*md, {g.vert(1, 1, 1)}) == 1);  // rule (i): 2 feature + 2 singular edges
    CHECK(n_feature_verts_at(*md, {g.vert(1, 0, 1)}) == 0);  // the same curve through a regular vertex
}

TEST_CASE("features/consistency: s01c_cube without its feature edges and vertices gets them back") {
    const auto path = test_files::data_root() / "mc3d-samples" / "hex-me" / "s01c_cube_MC.hexex";
    if (!std::filesystem::exists(path)) {
        MESSAGE("no s01c_cube sample (set HEXCOLLAPSE_DATA); skipping");
        return;
    }
    io::HexexModel hm = io::read_hexex(path);
    std::vector<Edge> given = hm.feature_edges;
    std::vector<Vert> given_v = hm.feature_verts;
    REQUIRE(given.size() == 96);  // the 12 sharp edges; every boundary face is a feature face
    hm.feature_edges.clear();
    hm.feature_verts.clear();
    BuildStats st;
    const auto md = io::build_model(hm, {.stats = &st});
    check_valid(*md);
    CHECK(st.derived_feature_edges == 96);  // two feature faces with different normal axes
    CHECK(st.derived_feature_verts == 8);   // three feature edges
    std::sort(given.begin(), given.end());
    std::sort(given_v.begin(), given_v.end());
    CHECK(md->feature_edges == given);
    CHECK(md->feature_verts == given_v);
}
