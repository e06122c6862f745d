/// engine/param: the cube rotation group, exact transitions, face transitions, singular edges.
#include <doctest/doctest.h>

#include <Eigen/Dense>
#include <set>
#include <vector>

#include "core/str.hpp"
#include "grid_fixture.hpp"
#include "param/charts.hpp"
#include "param/rotation.hpp"
#include "param/singular.hpp"
#include "param/transition.hpp"

using namespace hexc;
using fixtures::kuhn_grid;
using fixtures::sector_ring;

namespace {

Eigen::Matrix3i matrix(RotId r) {
    Eigen::Matrix3i m = Eigen::Matrix3i::Zero();
    const Rotation& x = kCubeRotations[r];
    for (int i = 0; i < 3; ++i) m(i, x.src[i]) = x.sign[i];
    return m;
}

Vec3Q q(const mpq_class& a, const mpq_class& b, const mpq_class& c) { return {a, b, c}; }

/// A chart shift that no double holds exactly (thirds and sevenths).
Transition odd_transition(RotId r) { return {r, q(mpq_class(1, 3), mpq_class(-22, 7), mpq_class(5))}; }

/// Every tet of `m` with its chart mapped by per_tet(t) (exact), returned as exact charts; tet_uvw gets
/// the rounded values.
std::vector<Vec3Q> remap_charts(TetMesh& m, const std::function<Transition(Tet)>& per_tet) {
    std::vector<Vec3Q> exact = exact_charts(m);
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t) {
        const Transition tr = per_tet(Tet{t});
        for (int i = 0; i < 4; ++i) {
            exact[4 * t + i] = map_point(tr, exact[4 * t + i]);
            m.tet_uvw[4 * t + i] = round_to_double(exact[4 * t + i]);
        }
    }
    return exact;
}

}  // namespace

TEST_CASE("param/rotation group: 24 distinct proper rotations, identity first, closed under chain and inverse") {
    std::set<std::vector<int>> seen;
    for (RotId r = 0; r < 24; ++r) {
        const Eigen::Matrix3i m = matrix(r);
        CHECK(m.cast<double>().determinant() == 1.0);
        seen.insert(std::vector<int>(m.data(), m.data() + 9));
        CHECK(rot_id(kCubeRotations[r]) == r);
        CHECK(rot_chain(r, rot_inverse(r)) == kRotIdentity);
        CHECK(rot_chain(rot_inverse(r), r) == kRotIdentity);
        for (RotId s = 0; s < 24; ++s) CHECK(matrix(rot_chain(r, s)) == matrix(s) * matrix(r));  // r, then s
    }
    CHECK(seen.size() == 24);
    CHECK(matrix(kRotIdentity) == Eigen::Matrix3i::Identity());
    CHECK(rot_name(kRotIdentity) == "(+U +V +W)");
}

TEST_CASE("param/rotation group: quarter turns about signed axes") {
    // +90° about +W: +U -> +V, i.e. (u, v, w) -> (-v, u, w)
    const RotId w90 = rot_id({{1, 0, 2}, {-1, 1, 1}});
    REQUIRE(w90 < 24);
    CHECK(rot_quarter_turns(w90, 2, false) == 1);
    CHECK(rot_quarter_turns(w90, 2, true) == 3);  // the same map is -90° about -W
    CHECK(rot_quarter_turns(rot_chain(w90, w90), 2, false) == 2);
    CHECK(rot_quarter_turns(rot_inverse(w90), 2, false) == 3);
    CHECK(rot_quarter_turns(w90, 0, false) == -1);  // moves U
    CHECK(rot_quarter_turns(kRotIdentity, 1, true) == 0);
    int moved = 0;
    for (RotId r = 0; r < 24; ++r) {
        int fixes = 0;
        for (int a = 0; a < 3; ++a) fixes += rot_quarter_turns(r, a, false) > 0;
        moved += fixes;
        if (r != kRotIdentity) CHECK(fixes <= 1);  // a non-identity rotation has one axis, if an axis-aligned one
    }
    CHECK(moved == 9);  // 3 axes x (90°, 180°, 270°)
}

TEST_CASE("param/fit_transition: every rotation with a rational shift is found exactly") {
    const std::array<Vec3Q, 3> x{q(mpq_class(1, 3), 2, 0), q(3, mpq_class(-5, 2), 1), q(0, 1, mpq_class(7, 11))};
    for (RotId r = 0; r < 24; ++r) {
        CAPTURE(int{r});
        const Transition tr = odd_transition(r);
        std::array<Vec3Q, 3> y;
        for (int i = 0; i < 3; ++i) y[i] = map_point(tr, x[i]);
        const auto fit = fit_transition(x, y);
        REQUIRE(fit);
        CHECK(*fit == tr);
        CHECK(chain(tr, inverse(tr)).is_identity());
        CHECK(chain(inverse(tr), tr).is_identity());
        const Transition two = chain(tr, odd_transition(23 - r));
        for (int i = 0; i < 3; ++i) CHECK(map_point(two, x[i]) == map_point(odd_transition(23 - r), y[i]));
    }
    CHECK(fit_transition(x, x)->is_identity());
    // a scaled copy has no rigid fit; neither does a reflection
    std::array<Vec3Q, 3> scaled = x, mirrored = x;
    for (auto& p : scaled) p[0] *= 2;
    for (auto& p : mirrored) p[2] = -p[2];
    CHECK_FALSE(fit_transition(x, scaled));
    CHECK_FALSE(fit_transition(x, mirrored));
    CHECK(to_string(odd_transition(0)) == "rotation (+U +V +W), shift (1/3 -22/7 5)");
}

TEST_CASE("param/round_to_double: nearest, ties to even") {
    CHECK(round_to_double(mpq_class(1, 3)) == 1.0 / 3.0);
    CHECK(round_to_double(mpq_class(-2, 3)) == -2.0 / 3.0);
    CHECK(round_to_double(mpq_class(5)) == 5.0);
    // 1 + 2^-53 is a tie between 1 and 1 + 2^-52: to even (1)
    mpq_class tie(1);
    tie += mpq_class(1, mpz_class(1) << 53);
    CHECK(round_to_double(tie) == 1.0);
    mpq_class above = tie + mpq_class(1, mpz_class(1) << 80);
    CHECK(round_to_double(above) == std::nextafter(1.0, 2.0));
}

TEST_CASE("param/face transitions: a grid whose right half is rotated and shifted") {
    for (const RotId r : {RotId{5}, RotId{17}, RotId{23}}) {
        CAPTURE(int{r});
        auto g = kuhn_grid(4, 2, 1);
        const std::vector<Vec3Q> exact = remap_charts(g.mesh, [&](Tet t) {
            Vec3 c = Vec3::Zero();
            for (int i = 0; i < 4; ++i) c += g.mesh.pos(g.mesh.vert(t, i)) / 4;
            return c.x() > 2 ? odd_transition(r) : Transition{};
        });
        const FaceTransitions tr = face_transitions(g.mesh, exact_charts(g.mesh, exact));
        CHECK(tr.n_faces() == 2 * 2 * 1);  // the plane x = 2: 2 x 1 unit squares, 2 triangles each
        for (const HalfFace h : tr.faces()) {
            const bool left = g.mesh.pos(g.mesh.vert(tet_of(h), lf_of(h))).x() < 2;  // h's tet is left of the plane
            CHECK(tr.at(h) == (left ? odd_transition(r) : inverse(odd_transition(r))));
            CHECK(tr.at(g.mesh.opp(h)) == inverse(tr.at(h)));
        }
        // the doubles alone cannot be related exactly (1/3 and -22/7 are rounded)
        CHECK_THROWS_WITH_AS((void)face_transitions(g.mesh, exact_charts(g.mesh)),
                             doctest::Contains("no cube rotation + translation relates them exactly"), ParamError);
        const SingularEdges s = find_singular_edges(g.mesh, exact, tr);
        CHECK(s.interior == 0);
        CHECK(s.boundary_90 == 4 * (4 + 2 + 1));  // the 12 box edges, in unit edges
        CHECK(s.boundary_270 == 0);
    }
}

TEST_CASE("param/singular edges: valence 3 and 5 at the centre of a sector ring, valence 4 regular") {
    for (const int k : {3, 4, 5}) {
        CAPTURE(k);
        auto r = sector_ring(k, 2, 2);
        // arbitrary per-sector chart changes on top of the quarter turns at the seams
        const std::vector<Vec3Q> exact = remap_charts(r.mesh, [&](Tet t) { return odd_transition(RotId(7 * r.tet_sector[t.v] % 24)); });
        const FaceTransitions tr = face_transitions(r.mesh, exact);
        CHECK(tr.n_faces() == static_cast<std::uint32_t>(k * 2 * 2 * 2));  // each seam: 2 x 2 squares
        const SingularEdges s = find_singular_edges(r.mesh, exact, tr);
        const Edge c0 = r.mesh.find_edge(Vert{0}, Vert{1}), c1 = r.mesh.find_edge(Vert{1}, Vert{2});  // the centre column
        REQUIRE(c0.valid());
        REQUIRE(c1.valid());
        CHECK(s.index(c0) == k - 4);
        CHECK(s.index(c1) == k - 4);
        CHECK(s.interior == (k == 4 ? 0u : 2u));
        CHECK(s.valence3 == (k == 3 ? 2u : 0u));
        CHECK(s.valence5 == (k == 5 ? 2u : 0u));
        CHECK(param_angle_sum(r.mesh, c0) == doctest::Approx(k * std::numbers::pi / 2));
        // walking right-handed about the edge, a valence-3 edge comes back turned by +90° about itself
        const RotId hol = edge_holonomy(r.mesh, tr, c0);
        std::vector<RingTet> ring;
        r.mesh.edge_ring(c0, ring);
        const Vec3Q &a = exact[4 * ring[0].t.v + ring[0].la], &b = exact[4 * ring[0].t.v + ring[0].lb];
        int ax = -1;
        for (int i = 0; i < 3; ++i)
            if (a[i] != b[i]) ax = i;
        REQUIRE(ax >= 0);
        CHECK(rot_quarter_turns(hol, ax, b[ax] < a[ax]) == (4 - k + 4) % 4);
        // the outer rim: per sector 4 n rim edges at top and bottom and h at the outer corner, all convex
        CHECK(s.boundary_90 == static_cast<std::uint32_t>(k * (4 * 2 + 2)));
        CHECK(s.boundary_270 == 0);
        CHECK(s.boundary_other == 0);
    }
}

TEST_CASE("param/singular edges: boundary 90° and 270° edges of a frame") {
    // 3 x 3 x 1 cubes without the middle one: the hole's 4 vertical edges are concave
    const auto g = kuhn_grid(3, 3, 1, [](int i, int j, int) { return !(i == 1 && j == 1); });
    const auto exact = exact_charts(g.mesh);
    const SingularEdges s = find_singular_edges(g.mesh, exact, face_transitions(g.mesh, exact));
    CHECK(s.interior == 0);
    CHECK(s.boundary_270 == 4);
    CHECK(s.boundary_90 == 4 + 2 * 12 + 2 * 4);  // outer vertical edges; outer and hole outlines at top and bottom
    const Edge concave = g.mesh.find_edge(g.vert(1, 1, 0), g.vert(1, 1, 1));
    REQUIRE(concave.valid());
    CHECK(s.index(concave) == 1);
    CHECK(param_angle_sum(g.mesh, concave) == doctest::Approx(3 * std::numbers::pi / 2));
}

TEST_CASE("param/errors name the face or edge") {
    SUBCASE("charts no transition relates") {
        auto g = kuhn_grid(2, 2, 2);
        Tet inner;
        for (std::uint32_t t = 0; t < g.mesh.n_tets() && !inner.valid(); ++t)
            if (g.mesh.local_vert(Tet{t}, g.vert(1, 1, 1)) >= 0) inner = Tet{t};
        g.mesh.tet_uvw[4 * inner.v + g.mesh.local_vert(inner, g.vert(1, 1, 1))] += Vec3(0.25, 0.5, 0.125);
        const std::string msg = str("tet ", inner.v, " face");
        CHECK_THROWS_WITH_AS((void)face_transitions(g.mesh, exact_charts(g.mesh)), doctest::Contains(msg.c_str()), ParamError);
    }
    SUBCASE("exact charts of the wrong size") {
        const auto g = kuhn_grid(1, 1, 1);
        const std::vector<Vec3Q> few(3);
        CHECK_THROWS_WITH_AS((void)exact_charts(g.mesh, few), doctest::Contains("3 corner values for 6 tet slots"), ParamError);
    }
}
