/// engine/mesh/subdivide and io/refine: the 1:8 tables, exact counts per level, exact midpoints in each
/// tet's own chart, orientation, walls and features carried, round trips, a real sample, and every error
/// path of `hexcollapse refine`.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "check/check_topology.hpp"
#include "cli/cli.hpp"
#include "core/str.hpp"
#include "io/hexex.hpp"
#include "io/refine.hpp"
#include "mesh/subdivide.hpp"
#include "test_files.hpp"
#include "cli_run.hpp"

namespace fs = std::filesystem;
using namespace hexc;
using namespace hexc::test_files;
using io::HexexModel;

namespace {

std::string to_text(const HexexModel& m) {
    std::ostringstream os;
    io::write_hexex(os, m);
    return os.str();
}

std::string q_token(const mpq_class& q) {
    return q.get_den() == 1 ? q.get_num().get_str() : q.get_str();
}

/// Two tets sharing the face (1 2 3), each with its own chart: A's is (x/3 + 1 + 2^-80, y/3 + 1/7, z), B's
/// that chart turned a quarter about w and shifted (a transition across the shared face). The charts use
/// non-dyadic rationals, a rational that is no double (81 bits), and plain decimals. Walls and features as in
/// test_hexex.cpp.
std::string two_tet_file(bool walls = true, bool features = true) {
    const std::vector<std::array<int, 3>> pos = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
    const mpq_class tiny = mpq_class(1) + mpq_class(mpz_class(1), mpz_class(1) << 80);
    const auto chart_a = [&](const std::array<int, 3>& p) {
        return std::array<mpq_class, 3>{mpq_class(p[0], 3) + tiny, mpq_class(p[1], 3) + mpq_class(1, 7),
                                        mpq_class(p[2])};
    };
    const auto chart_b = [&](const std::array<int, 3>& p) {
        const auto a = chart_a(p);
        return std::array<mpq_class, 3>{-a[1] + 5, a[0], a[2] + mpq_class(1, 2)};
    };
    std::string s = "5\n";
    for (const auto& p : pos) s += str(p[0], " ", p[1], " ", p[2], "\n");
    s += "2\n";
    const std::array<std::array<int, 4>, 2> tets{{{0, 1, 2, 3}, {1, 2, 3, 4}}};
    for (int t = 0; t < 2; ++t) {
        for (const int v : tets[static_cast<std::size_t>(t)]) s += str(v, " ");
        for (const int v : tets[static_cast<std::size_t>(t)]) {
            const auto u =
                t == 0 ? chart_a(pos[static_cast<std::size_t>(v)]) : chart_b(pos[static_cast<std::size_t>(v)]);
            for (const auto& x : u) s += str(" ", q_token(x));  // NB: not " " + ...: GCC 12 -O3 -Wrestrict
        }
        s += "\n";
    }
    if (walls) s += "3\n0 2 1 0\n1 2 3 0.5\n4 3 2 1.5\n";
    if (features) s += "1 1 2\n0\n0 1\n1 0 2\n3 2 1\n";
    return s;
}

std::array<std::uint32_t, 3> sorted(std::array<Vert, 3> f) {
    std::array<std::uint32_t, 3> k{f[0].v, f[1].v, f[2].v};
    std::sort(k.begin(), k.end());
    return k;
}

bool same_cycle(const std::array<Vert, 3>& p, const std::array<Vert, 3>& q) {
    for (int r = 0; r < 3; ++r)
        if (p[0] == q[r] && p[1] == q[(r + 1) % 3] && p[2] == q[(r + 2) % 3]) return true;
    return false;
}

/// Every fact of one level that does not depend on the diagonal: counts, positions, exact parameters of
/// every child corner in its parent's chart (a corner, or the average of the two ends of an edge), doubles
/// nearest to them, positive orientation in XYZ and exactly in UVW, the diagonal the shortest in XYZ,
/// walls and features carried. `exact`: the parent has exact values.
void check_level(const HexexModel& p, const HexexModel& c, bool exact) {
    const TetMesh& pm = p.mesh;
    const TetMesh& cm = c.mesh;
    const std::uint32_t V = pm.n_verts();
    REQUIRE(cm.n_tets() == 8 * pm.n_tets());
    REQUIRE(cm.n_verts() == V + pm.n_edges());
    CHECK(cm.n_edges() == 2 * pm.n_edges() + 3 * pm.n_faces() + pm.n_tets());
    CHECK(cm.n_faces() == 4 * pm.n_faces() + 8 * pm.n_tets());
    const auto violations = check_topology(cm);
    REQUIRE_MESSAGE(violations.empty(), first_violation(violations));
    for (std::uint32_t v = 0; v < V; ++v) REQUIRE(cm.pos(Vert{v}) == pm.pos(Vert{v}));
    for (std::uint32_t e = 0; e < pm.n_edges(); ++e)
        REQUIRE(cm.pos(Vert{V + e}) == (pm.pos(pm.edge_v(Edge{e}, 0)) + pm.pos(pm.edge_v(Edge{e}, 1))) * 0.5);
    REQUIRE(c.has_exact() == exact);
    double vol_p = 0, vol_c = 0;
    for (std::uint32_t t = 0; t < pm.n_tets(); ++t) {
        vol_p += pm.volume6(Tet{t});
        std::map<std::uint32_t, int> on_all_octa;  // vertex -> number of octahedron children holding it
        for (std::uint32_t k = 0; k < 8; ++k) {
            const Tet ct{8 * t + k};
            vol_c += cm.volume6(ct);
            REQUIRE(orient3d(cm.pos(cm.vert(ct, 0)), cm.pos(cm.vert(ct, 1)), cm.pos(cm.vert(ct, 2)),
                             cm.pos(cm.vert(ct, 3))) > 0);
            std::array<Vec3Q, 4> q;
            for (int i = 0; i < 4; ++i) {
                const Vert v = cm.vert(ct, i);
                const std::uint32_t corner = 4 * ct.v + static_cast<std::uint32_t>(i);
                if (k >= 4) ++on_all_octa[v.v];
                if (k < 4) REQUIRE((v.v < V) == (i == static_cast<int>(k)));  // corner child k keeps corner k
                std::array<int, 2> ends;
                if (v.v < V) {
                    ends = {pm.local_vert(Tet{t}, v), pm.local_vert(Tet{t}, v)};
                } else {
                    const int le = pm.local_edge(Tet{t}, Edge{v.v - V});
                    REQUIRE(le >= 0);
                    ends = {local::edge_vert[static_cast<std::size_t>(le)][0],
                            local::edge_vert[static_cast<std::size_t>(le)][1]};
                }
                REQUIRE(ends[0] >= 0);
                const std::uint32_t a = 4 * t + static_cast<std::uint32_t>(ends[0]),
                                    b = 4 * t + static_cast<std::uint32_t>(ends[1]);
                for (std::size_t x = 0; x < 3; ++x) {
                    const int xi = static_cast<int>(x);
                    if (exact) {
                        const mpq_class want = (p.exact_uvw[a][x] + p.exact_uvw[b][x]) / 2;
                        REQUIRE(c.exact_uvw[corner][x] == want);
                        REQUIRE(cm.tet_uvw[corner][xi] == io::nearest_double(want));
                        q[static_cast<std::size_t>(i)][x] = want;
                    } else {
                        REQUIRE(cm.tet_uvw[corner][xi] == (pm.tet_uvw[a][xi] + pm.tet_uvw[b][xi]) * 0.5);
                    }
                }
            }
            if (exact) {
                const std::array<Vec3, 4> d{cm.tet_uvw[4 * ct.v], cm.tet_uvw[4 * ct.v + 1], cm.tet_uvw[4 * ct.v + 2],
                                            cm.tet_uvw[4 * ct.v + 3]};
                REQUIRE(io::orient3d_chart(d, {&q[0], &q[1], &q[2], &q[3]}, false) > 0);
            } else {
                const Vec3* u = &cm.tet_uvw[4 * ct.v];
                REQUIRE(orient3d(u[0], u[1], u[2], u[3]) > 0);
            }
        }
        // The diagonal: the two midpoints in all four octahedron children; no other diagonal is shorter.
        std::vector<std::uint32_t> diag;
        for (const auto& [v, n] : on_all_octa)
            if (n == 4) diag.push_back(v);
        REQUIRE(diag.size() == 2);
        const double len = (cm.pos(Vert{diag[0]}) - cm.pos(Vert{diag[1]})).squaredNorm();
        for (int k = 0; k < 3; ++k) {
            const Vec3 a = cm.pos(Vert{V + pm.edge(Tet{t}, k).v}), b = cm.pos(Vert{V + pm.edge(Tet{t}, 5 - k).v});
            CHECK(len <= (a - b).squaredNorm());
        }
    }
    CHECK(std::abs(vol_c - vol_p) <= 1e-12 * std::abs(vol_p));

    // walls: 4 per parent wall, in the documented order and orientation, on the parent's side
    CHECK(c.has_walls == p.has_walls);
    REQUIRE(c.walls.size() == 4 * p.walls.size());
    REQUIRE(c.wall_hf.size() == c.walls.size());
    for (std::size_t w = 0; w < p.walls.size(); ++w) {
        const auto& f = p.walls[w];
        const auto mid = [&](Vert a, Vert b) { return Vert{V + pm.find_edge(a, b).v}; };
        const Vert mab = mid(f[0], f[1]), mbc = mid(f[1], f[2]), mca = mid(f[2], f[0]);
        const std::array<std::array<Vert, 3>, 4> want{
            {{f[0], mab, mca}, {mab, f[1], mbc}, {mca, mbc, f[2]}, {mab, mbc, mca}}};
        const bool given_side = same_cycle(pm.hf_verts(p.wall_hf[w]), f);
        for (std::size_t s = 0; s < 4; ++s) {
            const std::size_t cw = 4 * w + s;
            REQUIRE(c.walls[cw] == want[s]);
            CHECK(c.wall_dist[cw] == p.wall_dist[w]);
            const HalfFace h = c.wall_hf[cw];
            CHECK(tet_of(h).v / 8 == tet_of(p.wall_hf[w]).v);
            CHECK(sorted(cm.hf_verts(h)) == sorted(c.walls[cw]));
            CHECK(same_cycle(cm.hf_verts(h), c.walls[cw]) == given_side);
            CHECK(cm.is_boundary(h) == pm.is_boundary(p.wall_hf[w]));
        }
    }
    // features: vertices kept, edges halved, faces in 4 on the same side
    CHECK(c.has_features == p.has_features);
    CHECK(c.feature_verts == p.feature_verts);
    REQUIRE(c.feature_edges.size() == 2 * p.feature_edges.size());
    for (std::size_t i = 0; i < p.feature_edges.size(); ++i) {
        const Vert a = pm.edge_v(p.feature_edges[i], 0), b = pm.edge_v(p.feature_edges[i], 1);
        const Vert m{V + p.feature_edges[i].v};
        const std::set<Vert> h0{cm.edge_v(c.feature_edges[2 * i], 0), cm.edge_v(c.feature_edges[2 * i], 1)};
        const std::set<Vert> h1{cm.edge_v(c.feature_edges[2 * i + 1], 0), cm.edge_v(c.feature_edges[2 * i + 1], 1)};
        CHECK(h0 == std::set<Vert>{a, m});
        CHECK(h1 == std::set<Vert>{m, b});
    }
    REQUIRE(c.feature_faces.size() == 4 * p.feature_faces.size());
    for (std::size_t i = 0; i < p.feature_faces.size(); ++i) {
        const HalfFace h = p.feature_faces[i];
        std::set<std::uint32_t> verts;
        for (std::size_t s = 0; s < 4; ++s) {
            const HalfFace ch = c.feature_faces[4 * i + s];
            CHECK(tet_of(ch).v / 8 == tet_of(h).v);
            for (const Vert v : cm.hf_verts(ch)) verts.insert(v.v);
        }
        // the 4 sub-faces cover the face's 3 corners and 3 edge midpoints
        std::set<std::uint32_t> want;
        const auto f = pm.hf_verts(h);
        for (int j = 0; j < 3; ++j) {
            want.insert(f[static_cast<std::size_t>(j)].v);
            want.insert(V + pm.find_edge(f[static_cast<std::size_t>(j)], f[static_cast<std::size_t>((j + 1) % 3)]).v);
        }
        CHECK(verts == want);
    }
}

/// write -> parse gives the same model (exact values included), and the text is byte-stable.
void check_round_trip(const HexexModel& m) {
    const std::string s1 = to_text(m);
    const HexexModel b = io::parse_hexex(s1, "refined");
    CHECK(to_text(b) == s1);
    CHECK(b.mesh.vert_pos == m.mesh.vert_pos);
    CHECK(b.mesh.tet_vert == m.mesh.tet_vert);
    CHECK(b.mesh.tet_edge == m.mesh.tet_edge);
    CHECK(b.mesh.tet_uvw == m.mesh.tet_uvw);
    CHECK(b.exact_uvw == m.exact_uvw);
    CHECK(b.walls == m.walls);
    CHECK(b.wall_hf == m.wall_hf);
    CHECK(b.wall_dist == m.wall_dist);
    CHECK(b.feature_verts == m.feature_verts);
    CHECK(b.feature_edges == m.feature_edges);
    CHECK(b.feature_faces == m.feature_faces);
    CHECK(b.n_rational_tokens == m.n_rational_tokens);
    CHECK(b.corner_rational == m.corner_rational);
}

}  // namespace

// ---- the tables ------------------------------------------------------------------------------------

TEST_CASE("subdivide/tables: children tile the reference tet, sub-faces keep their orientation") {
    const auto& pts = subdiv::child_points();
    const auto& faces = subdiv::child_faces();
    const auto& subs = subdiv::sub_triangle_points();
    // Reference points (doubled coordinates) and exact child volumes: 8 children of 1/8 each.
    const std::array<Vec3, 4> corner{Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 2, 0), Vec3(0, 0, 2)};
    std::array<Vec3, 10> p;
    for (int i = 0; i < 4; ++i) p[static_cast<std::size_t>(i)] = corner[static_cast<std::size_t>(i)];
    for (int k = 0; k < 6; ++k)
        p[static_cast<std::size_t>(4 + k)] = (corner[local::edge_vert[static_cast<std::size_t>(k)][0]] +
                                              corner[local::edge_vert[static_cast<std::size_t>(k)][1]]) /
                                             2;
    for (int d = 0; d < 3; ++d) {
        CAPTURE(d);
        double vol = 0;
        std::set<std::array<std::uint8_t, 3>> all_faces;
        for (int c = 0; c < 8; ++c) {
            const auto& q = pts[static_cast<std::size_t>(d)][static_cast<std::size_t>(c)];
            CHECK(det3(p[q[0]], p[q[1]], p[q[2]], p[q[3]]) == 1.0);  // 8 / 8: every child has volume 1/8
            vol += det3(p[q[0]], p[q[1]], p[q[2]], p[q[3]]);
            for (int lf = 0; lf < 4; ++lf) {
                std::array<std::uint8_t, 3> f;
                for (int j = 0; j < 3; ++j)
                    f[static_cast<std::size_t>(j)] =
                        q[local::face_vert[static_cast<std::size_t>(lf)][static_cast<std::size_t>(j)]];
                std::sort(f.begin(), f.end());
                all_faces.insert(f);
            }
            if (c < 4) {  // corner child c: the parent's numbering, corner c kept
                for (int j = 0; j < 4; ++j)
                    CHECK(q[static_cast<std::size_t>(j)] ==
                          (j == c ? c : 4 + local::edge_of[static_cast<std::size_t>(c)][static_cast<std::size_t>(j)]));
            } else {  // octahedron child: the diagonal's ends plus two equator points
                CHECK(std::count(q.begin(), q.end(), 4 + d) == 1);
                CHECK(std::count(q.begin(), q.end(), 9 - d) == 1);
                CHECK(*std::min_element(q.begin(), q.end()) >= 4);
            }
        }
        CHECK(vol == 8.0);
        CHECK(all_faces.size() == 4 * 4 + 8);  // F' = 4F + 8T for one tet: 16 boundary, 8 inner faces
        for (int lf = 0; lf < 4; ++lf)
            for (int s = 0; s < 4; ++s) {
                const subdiv::ChildFace cf =
                    faces[static_cast<std::size_t>(d)][static_cast<std::size_t>(lf)][static_cast<std::size_t>(s)];
                const auto& q = pts[static_cast<std::size_t>(d)][cf.child];
                std::array<std::uint8_t, 3> got;
                for (int j = 0; j < 3; ++j)
                    got[static_cast<std::size_t>(j)] = q[local::face_vert[cf.lf][static_cast<std::size_t>(j)]];
                const auto& want = subs[static_cast<std::size_t>(lf)][static_cast<std::size_t>(s)];
                bool same = false;
                for (int r = 0; r < 3; ++r)
                    same = same || (got[0] == want[static_cast<std::size_t>(r)] &&
                                    got[1] == want[static_cast<std::size_t>((r + 1) % 3)] &&
                                    got[2] == want[static_cast<std::size_t>((r + 2) % 3)]);
                CHECK_MESSAGE(same, "d ", d, " lf ", lf, " s ", s);
                if (s < 3)
                    CHECK(cf.child == local::face_vert[static_cast<std::size_t>(lf)][static_cast<std::size_t>(s)]);
            }
    }
}

// ---- subdivide_1to8 ---------------------------------------------------------------------------------

TEST_CASE("subdivide_1to8/single tet and two tets: exact counts") {
    const std::vector<Vec3> pos = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(1, 1, 1)};
    const std::vector<std::array<std::uint32_t, 4>> one = {{0, 1, 2, 3}}, two = {{0, 1, 2, 3}, {1, 2, 3, 4}};
    const TetMesh m1 = TetMesh::from_arrays(std::span(pos).first(4), one);
    const Subdivision s1 = subdivide_1to8(m1);
    CHECK(s1.mesh.n_verts() == 10);
    CHECK(s1.mesh.n_edges() == 25);
    CHECK(s1.mesh.n_faces() == 24);
    CHECK(s1.mesh.n_tets() == 8);
    CHECK(check_topology(s1.mesh).empty());
    const TetMesh m2 = TetMesh::from_arrays(pos, two);
    Subdivision s2 = subdivide_1to8(m2);
    CHECK(s2.mesh.n_verts() == 14);
    CHECK(s2.mesh.n_edges() == 2 * 9 + 3 * 7 + 2);
    CHECK(s2.mesh.n_faces() == 4 * 7 + 16);
    CHECK(s2.mesh.n_tets() == 16);
    CHECK(check_topology(s2.mesh).empty());
    // Twice more: 1024 tets; identity charts stay the identity (midpoints of dyadic doubles are exact).
    for (int l = 0; l < 2; ++l) s2 = subdivide_1to8(s2.mesh);
    CHECK(s2.mesh.n_tets() == 1024);
    CHECK(check_topology(s2.mesh).empty());
    for (std::uint32_t t = 0; t < s2.mesh.n_tets(); ++t)
        for (int i = 0; i < 4; ++i)
            REQUIRE(s2.mesh.tet_uvw[4 * t + static_cast<std::uint32_t>(i)] == s2.mesh.pos(s2.mesh.vert(Tet{t}, i)));
    // Deterministic: the same input gives the same output, bit for bit.
    const Subdivision again = subdivide_1to8(m2);
    const Subdivision first = subdivide_1to8(m2);
    CHECK(again.mesh.tet_vert == first.mesh.tet_vert);
    CHECK(again.diagonal == first.diagonal);
    // A mesh with dead elements is refused.
    TetMesh dead = m2;
    dead.free_tet(Tet{1});
    CHECK_THROWS_AS(static_cast<void>(subdivide_1to8(dead)), std::invalid_argument);
}

TEST_CASE("subdivide_1to8/the shortest diagonal, ties to the lowest") {
    // The corner tet (0,0,0) (1,0,0) (0,1,0) (0,0,1): its three diagonals all have length^2 1/2, so the tie
    // goes to d = 0. Moving one corner away lengthens some diagonals; the shortest must be taken.
    const std::vector<Vec3> pos = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)};
    const std::vector<std::array<std::uint32_t, 4>> one = {{0, 1, 2, 3}};
    CHECK(subdivide_1to8(TetMesh::from_arrays(pos, one)).diagonal[0] == 0);
    for (int stretch = 0; stretch < 3; ++stretch) {
        std::vector<Vec3> p = pos;
        p[static_cast<std::size_t>(1 + stretch)] *= 4;  // one corner far away: diagonals through its edges grow
        const TetMesh m = TetMesh::from_arrays(p, one);
        const Subdivision s = subdivide_1to8(m);
        double best = 1e300;
        for (int d = 0; d < 3; ++d)
            best = std::min(best,
                            (s.mesh.pos(Vert{4 + m.edge(Tet{0}, d).v}) - s.mesh.pos(Vert{4 + m.edge(Tet{0}, 5 - d).v}))
                                .squaredNorm());
        const int d = s.diagonal[0];
        CHECK(
            (s.mesh.pos(Vert{4 + m.edge(Tet{0}, d).v}) - s.mesh.pos(Vert{4 + m.edge(Tet{0}, 5 - d).v})).squaredNorm() ==
            best);
        CHECK(s.n_diagonal_fallbacks == 0);
    }
}

// ---- refine: the hand-written file --------------------------------------------------------------------

TEST_CASE("refine/hand-written file: counts x8, walls x4, features, exact midpoints, orientation") {
    const HexexModel m0 = io::parse_hexex(two_tet_file());
    REQUIRE(m0.has_exact());
    REQUIRE(m0.n_rational_tokens > 0);
    HexexModel prev = m0;
    for (int level = 1; level <= 3; ++level) {
        CAPTURE(level);
        io::RefineLevel st;
        const HexexModel next = io::refine_once(prev, &st);
        CHECK(st.tets == 2u << (3 * level));
        CHECK(st.verts == next.mesh.n_verts());
        CHECK(st.rational_tokens == next.n_rational_tokens);
        CHECK(st.rational_tokens > 0);  // 1/3, 1/7 and the 81-bit value stay no double
        check_level(prev, next, true);
        check_round_trip(next);
        prev = next;
    }
    // refine() = refine_once repeated, with one stats entry per level
    std::vector<io::RefineLevel> stats;
    const HexexModel r = io::refine(m0, 2, &stats);
    REQUIRE(stats.size() == 2);
    CHECK(stats[1].tets == 128);
    CHECK(to_text(r) == to_text(io::refine_once(io::refine_once(m0))));
    CHECK(r.walls.size() == 3 * 16);
    CHECK(r.feature_verts.size() == 1);
    CHECK(r.feature_edges.size() == 4);
    CHECK(r.feature_faces.size() == 2 * 16);
    // 0 levels: the model as it was
    CHECK(to_text(io::refine(m0, 0)) == to_text(m0));
}

TEST_CASE("refine/plain files and files without features or walls") {
    for (const auto& [w, f] : {std::pair{false, false}, std::pair{true, false}, std::pair{false, true}}) {
        CAPTURE(w);
        CAPTURE(f);
        const HexexModel m = io::parse_hexex(two_tet_file(w, f));
        const HexexModel r = io::refine_once(m);
        check_level(m, r, true);
        CHECK(r.has_walls == w);
        CHECK(r.has_features == f);
        check_round_trip(r);
    }
}

TEST_CASE("refine/without exact values: rounded double midpoints, decimal output") {
    const HexexModel m = io::parse_hexex(two_tet_file(), "two", {.keep_exact = false});
    REQUIRE_FALSE(m.has_exact());
    const HexexModel r = io::refine_once(m);
    check_level(m, r, false);
    CHECK(r.n_rational_tokens == 0);
    CHECK(to_text(r).find('/') == std::string::npos);
    const HexexModel b = io::parse_hexex(to_text(r));
    CHECK(b.mesh.tet_uvw == r.mesh.tet_uvw);
    CHECK(to_text(b) == to_text(r));
}

TEST_CASE("refine/invalid models and the id limit are refused before any work") {
    HexexModel m = io::parse_hexex(two_tet_file());
    HexexModel bad = m;
    bad.wall_dist.pop_back();
    CHECK_THROWS_AS(static_cast<void>(io::refine_once(bad)), std::invalid_argument);
    bad = m;
    bad.exact_uvw.pop_back();
    CHECK_THROWS_AS(static_cast<void>(io::refine_once(bad)), std::invalid_argument);
    bad = m;
    bad.walls[0][0] = Vert{4};  // not on the wall's half-face
    CHECK_THROWS_AS(static_cast<void>(io::refine_once(bad)), std::invalid_argument);
    CHECK(io::refined_tet_count(2, 10) == 2ull << 30);
    CHECK(io::refined_tet_count(7745, 3) == 7745ull * 512);
    CHECK(io::refined_tet_count(1ull << 62, 2) == UINT64_MAX);
    try {
        static_cast<void>(io::refine(m, 10));
        FAIL("a refinement beyond the ids was started");
    } catch (const std::invalid_argument& e) {
        CHECK(std::string(e.what()).find("more than the 32-bit half-face ids allow") != std::string::npos);
    }
}

// ---- refine: a real sample ----------------------------------------------------------------------------

TEST_CASE("refine/a real MC3D sample, one level") {
    const fs::path root = data_root() / "mc3d-samples";
    std::vector<fs::path> files = files_under(root, ".hexex");
    if (files.empty()) {
        MESSAGE(str("no MC3D samples under ", root.string(), " (set HEXCOLLAPSE_DATA); skipping"));
        return;
    }
    // s15c_cylinder has the longest rationals (365 bits) and the most that are no double; else the first.
    fs::path f = files.front();
    for (const fs::path& x : files)
        if (x.filename().string().find("s15c_cylinder") != std::string::npos) f = x;
    CAPTURE(f.string());
    const HexexModel m = io::read_hexex(f);
    io::RefineLevel st;
    const HexexModel r = io::refine_once(m, &st);
    check_level(m, r, true);
    check_round_trip(r);
    MESSAGE(str(f.filename().string(), ": ", m.mesh.n_tets(), " -> ", r.mesh.n_tets(), " tets in ", st.seconds,
                " s; parameters no double ", st.rational_tokens, " of ", 12 * std::uint64_t{r.mesh.n_tets()},
                "; diagonal fallbacks ", st.diagonal_fallbacks, "; uvw flat after rounding ", st.uvw_rounding_flat));
}

// ---- hexcollapse refine -------------------------------------------------------------------------------

TEST_CASE("cli/refine: success, and every error path with its exit code and message") {
    TempDir d;
    const std::string in = d.file("two.hexex", two_tet_file()).string();
    const std::string out_path = (d.path / "out.hexex").string();
    std::string out, err;

    SUBCASE("success: two levels, readable, x64") {
        REQUIRE(run({"refine", in, "--levels", "2", "-o", out_path}, out, err) == cli::exit_ok);
        CHECK(err.empty());
        CHECK(out.find("level 2        128 tets") != std::string::npos);
        CHECK(out.find("peak memory") != std::string::npos);
        const HexexModel r = io::read_hexex(out_path);
        CHECK(r.mesh.n_tets() == 128);
        CHECK(r.walls.size() == 48);
        CHECK(to_text(r) == to_text(io::refine(io::parse_hexex(two_tet_file()), 2)));
        // --levels=0 rewrites; --no-exact writes decimals
        REQUIRE(run({"refine", in, "--levels=0", "-o", out_path}, out, err) == cli::exit_ok);
        CHECK(slurp(out_path) == to_text(io::parse_hexex(two_tet_file())));
        REQUIRE(run({"refine", "--no-exact", "-k", "1", in, "--output", out_path}, out, err) == cli::exit_ok);
        CHECK(slurp(out_path).find('/') == std::string::npos);
        CHECK(io::read_hexex(out_path).mesh.n_tets() == 16);
    }
    SUBCASE("help") {
        REQUIRE(run({"refine", "--help"}, out, err) == cli::exit_ok);
        CHECK(out.find("Usage: hexcollapse refine MODEL.hexex --levels K -o OUT.hexex") != std::string::npos);
        REQUIRE(run({"--help"}, out, err) == cli::exit_ok);
        CHECK(out.find("  refine ") != std::string::npos);
    }
    SUBCASE("errors") {
        struct Case {
            std::vector<std::string> args;
            int rc;
            std::string phrase;
        };
        const std::string missing = (d.path / "missing.hexex").string();
        const std::string bad_in = d.file("bad.hexex", "5\n0 0 0\n1 0 0\n").string();
        const std::vector<Case> cases = {
            {{"refine", missing, "--levels", "1", "-o", out_path},
             cli::exit_runtime,
             missing + ": cannot open for reading"},
            {{"refine", bad_in, "-o", out_path}, cli::exit_runtime, bad_in + ":4: unexpected end of file"},
            {{"refine", in, "--levels", "abc", "-o", out_path},
             cli::exit_usage,
             "invalid value 'abc' for --levels: expected an integer in [0, 10]"},
            {{"refine", in, "--levels", "-1", "-o", out_path}, cli::exit_usage, "invalid value '-1' for --levels"},
            {{"refine", in, "--levels", "11", "-o", out_path}, cli::exit_usage, "invalid value '11' for --levels"},
            {{"refine", in, "--levels", "2x", "-o", out_path}, cli::exit_usage, "invalid value '2x' for --levels"},
            {{"refine", in, "-o", out_path, "--levels"}, cli::exit_usage, "option '--levels' needs a value"},
            {{"refine", in, "--levels", "1"}, cli::exit_usage, "an output file is required: -o OUT.hexex"},
            {{"refine", "--levels", "1", "-o", out_path}, cli::exit_usage, "an input file is required"},
            {{"refine", in, in, "-o", out_path}, cli::exit_usage, "unexpected argument"},
            {{"refine", in, "--frobnicate", "-o", out_path}, cli::exit_usage, "unknown option '--frobnicate'"},
            {{"refine", in, "--no-exact=1", "-o", out_path}, cli::exit_usage, "option '--no-exact' takes no value"},
            {{"refine", in, "-o", ""}, cli::exit_usage, "option '-o' needs a file name"},
            {{"refine", in, "-o", (d.path / "no_such_dir" / "o.hexex").string()}, cli::exit_runtime, "does not exist"},
            {{"refine", in, "-o", d.path.string()}, cli::exit_runtime, "it is a directory"},
            {{"refine", in, "-o", "/proc/hexc_refine_test.hexex"}, cli::exit_runtime, "/proc/hexc_refine_test.hexex"},
            {{"refine", in, "--levels", "10", "-o", out_path},
             cli::exit_runtime,
             "more than the 32-bit half-face ids allow"},
        };
        for (const Case& c : cases) {
            std::string all;
            for (const auto& a : c.args) all += a + " ";
            CAPTURE(all);
            CHECK(run(c.args, out, err) == c.rc);
            CAPTURE(err);
            CHECK(err.find(c.phrase) != std::string::npos);
            if (c.rc == cli::exit_usage) CHECK(err.find("Try 'hexcollapse refine --help'") != std::string::npos);
            if (c.rc == cli::exit_runtime) CHECK(err.rfind("hexcollapse: error: ", 0) == 0);
        }
        // No failed run left a file or a temporary behind.
        CHECK(d.entries() == std::vector<std::string>{"bad.hexex", "two.hexex"});
    }
}
