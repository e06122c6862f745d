#include <doctest/doctest.h>

#include <numbers>
#include <string>

#include "check/check_topology.hpp"
#include "fixtures.hpp"

using namespace hexc;

TEST_CASE("build/single tet counts and topology") {
    const TetMesh m = fixtures::single_tet();
    CHECK(m.n_verts() == 4);
    CHECK(m.n_edges() == 6);
    CHECK(m.n_faces() == 4);
    CHECK(m.n_tets() == 1);
    CHECK(first_violation(check_topology(m)) == "");
    for (int lf = 0; lf < 4; ++lf) CHECK(m.is_boundary(hf(Tet{0}, lf)));
}

TEST_CASE("build/edge ring and boundary fan") {
    for (int k : {3, 4, 6, 9}) {
        CAPTURE(k);
        const TetMesh m = fixtures::edge_ring(k);
        CHECK(m.n_tets() == static_cast<std::uint32_t>(k));
        CHECK(m.n_verts() == static_cast<std::uint32_t>(k + 2));
        CHECK(first_violation(check_topology(m)) == "");
        const Edge axis = m.find_edge(Vert{0}, Vert{1});
        REQUIRE(axis.valid());
        CHECK_FALSE(m.is_boundary(axis));
        std::vector<RingTet> ring;
        m.edge_ring(axis, ring);
        CHECK(ring.size() == static_cast<std::size_t>(k));
        // consecutive ring tets share the face (a b d) of the earlier one; d of i is c of i+1
        for (std::size_t i = 0; i < ring.size(); ++i) {
            const RingTet& r = ring[i];
            const RingTet& n = ring[(i + 1) % ring.size()];
            CHECK(m.vert(r.t, r.ld) == m.vert(n.t, n.lc));
            CHECK(orient3d(m.pos(m.vert(r.t, r.la)), m.pos(m.vert(r.t, r.lb)), m.pos(m.vert(r.t, r.lc)),
                           m.pos(m.vert(r.t, r.ld))) > 0);
        }
        std::vector<Vert> link;
        m.edge_link(axis, link);
        CHECK(link.size() == static_cast<std::size_t>(k));
    }
    for (int k : {1, 2, 5}) {
        CAPTURE(k);
        const TetMesh m = fixtures::boundary_fan(k);
        CHECK(first_violation(check_topology(m)) == "");
        const Edge axis = m.find_edge(Vert{0}, Vert{1});
        CHECK(m.is_boundary(axis));
        std::vector<Vert> link;
        m.edge_link(axis, link);
        CHECK(link.size() == static_cast<std::size_t>(k + 1));
        std::vector<Tet> star;
        m.vert_star(Vert{0}, star);
        CHECK(star.size() == static_cast<std::size_t>(k));
    }
}

TEST_CASE("build/TetGen ball is a valid closed ball") {
    const TetMesh m = fixtures::tetgen_ball(3000);
    CHECK(first_violation(check_topology(m)) == "");
    CHECK(m.n_tets() > 1500);
    CHECK(m.n_tets() < 7500);  // "approximate": the icosphere surface sets a floor
    // Euler characteristic of a ball: V - E + F - T = 1
    CHECK(static_cast<long>(m.n_verts()) - m.n_edges() + m.n_faces() - m.n_tets() == 1);
    // the volume is the inscribed icosphere's: a little less than 4/3 pi
    const double vol = fixtures::total_volume6(m) / 6;
    CHECK(vol > 3.5);
    CHECK(vol < 4.0 / 3.0 * std::numbers::pi);
}

TEST_CASE("build/bad input is rejected with the element named") {
    const std::vector<Vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
    auto throws_with = [&](std::vector<std::array<std::uint32_t, 4>> t, const std::string& what,
                           OrientationPolicy pol = OrientationPolicy::reject) {
        try {
            (void)TetMesh::from_arrays(p, t, {}, pol);
        } catch (const MeshError& e) {
            CHECK_MESSAGE(std::string(e.what()).find(what) != std::string::npos, e.what());
            return;
        }
        FAIL("no MeshError for ", what);
    };
    throws_with({{0, 1, 2, 7}}, "tet 0: vertex index 7 out of range");
    throws_with({{0, 1, 1, 3}}, "tet 0: vertex 1 repeated");
    throws_with({{0, 2, 1, 3}}, "tet 0: negative volume");
    throws_with({{0, 1, 2, 3}, {0, 1, 2, 4}}, "same side");  // both above the face (0 1 2)
    const std::vector<Vec3> flat = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
    CHECK_THROWS_WITH_AS((void)TetMesh::from_arrays(flat, std::vector<std::array<std::uint32_t, 4>>{{0, 1, 2, 3}}),
                         doctest::Contains("zero volume"), MeshError);
    // orientation fix: the inverted tet is repaired, uvw swapped along
    const std::vector<Vec3> uvw = {{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}};
    const TetMesh fixed = TetMesh::from_arrays(std::span(p).first(4), std::vector<std::array<std::uint32_t, 4>>{{0, 2, 1, 3}},
                                               uvw, OrientationPolicy::fix);
    CHECK(first_violation(check_topology(fixed)) == "");
    CHECK(fixed.tet_uvw[fixed.local_vert(Tet{0}, Vert{1})] == Vec3(1, 0, 0));  // input corner 2 of vertex 1
    // unused vertex
    CHECK_THROWS_WITH_AS((void)TetMesh::from_arrays(p, std::vector<std::array<std::uint32_t, 4>>{{0, 1, 2, 3}}),
                         doctest::Contains("vertex 4 is not used"), MeshError);
}

TEST_CASE("build/non-manifold face is rejected") {
    // three tets on one face (0 1 2): apexes above, below and above again
    const std::vector<Vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.2, 0.2, 1}, {0.2, 0.2, -1}, {0.3, 0.3, 2}};
    const std::vector<std::array<std::uint32_t, 4>> t = {{0, 1, 2, 3}, {0, 2, 1, 4}, {0, 1, 2, 5}};
    CHECK_THROWS_WITH_AS((void)TetMesh::from_arrays(p, t), doctest::Contains("non-manifold"), MeshError);
}
