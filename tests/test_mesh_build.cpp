#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "check/check_topology.hpp"
#include "fixtures.hpp"
#include "mesh/ops.hpp"
#include "mesh/spatial_sort.hpp"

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

TEST_CASE("build/hilbert_key orders a grid as a path of face neighbours") {
    // The Hilbert curve's defining property (Morton order jumps): cells of a 2^3 x 2^3 x 2^3 grid sorted
    // by the key of their centres are consecutive face neighbours.
    constexpr int n = 8;
    std::vector<std::pair<std::uint64_t, std::array<int, 3>>> cells;
    const Vec3 lo(0, 0, 0), hi(n, n, n);
    for (int x = 0; x < n; ++x)
        for (int y = 0; y < n; ++y)
            for (int z = 0; z < n; ++z) cells.push_back({hilbert_key(Vec3(x + 0.5, y + 0.5, z + 0.5), lo, hi), {x, y, z}});
    std::sort(cells.begin(), cells.end());
    for (std::size_t i = 1; i < cells.size(); ++i) {
        CHECK(cells[i].first != cells[i - 1].first);
        const auto& p = cells[i - 1].second;
        const auto& q = cells[i].second;
        CHECK(std::abs(p[0] - q[0]) + std::abs(p[1] - q[1]) + std::abs(p[2] - q[2]) == 1);
    }
}

namespace {

struct CompactSpy : MeshListener {
    int compacts = 0;
    void on_change(const TetMesh&, const MeshDelta&) override {}
    void on_compact(const TetMesh&, const Compaction&) override { ++compacts; }
};

/// Mean |t - t'| over the interior faces (t, t'): how far apart face neighbours lie in the store.
double mean_neighbour_gap(const TetMesh& m) {
    double sum = 0;
    std::size_t n = 0;
    for (std::uint32_t h = 0; h < m.tet_adj.size(); ++h)
        if (m.alive(tet_of(HalfFace{h})) && m.tet_adj[h].valid()) {
            sum += std::abs(double(h / 4) - double(tet_of(m.tet_adj[h]).v));
            ++n;
        }
    return sum / double(n);
}

}  // namespace

TEST_CASE("build/spatial_sort renumbers without changing the mesh") {
    synth::ShapeOptions opt{synth::Shape::ball, 2000};
    opt.spatial_sort = false;
    const TetMesh raw = synth::tetgen_shape(opt);
    TetMesh m = raw;
    // dead elements on the free lists: split 20 tets, collapse the centres back
    for (std::uint32_t t = 0; t < 20; ++t) {
        const SplitTetResult s = split_tet(m, Tet{7 * t}, Eigen::Vector4d::Constant(0.25));
        REQUIRE(s.ok());
        REQUIRE(collapse_edge(m, m.edge(s.tets[1], 0), s.v).ok());
    }
    REQUIRE(m.tet_free.valid());
    const TetMesh before = m;
    CompactSpy spy;
    m.listener = &spy;
    const Compaction c = spatial_sort(m);
    CHECK(spy.compacts == 1);
    CHECK(m.listener == &spy);
    CHECK(first_violation(check_topology(m)) == "");
    CHECK(m.n_tets() == before.n_tets());
    CHECK(m.n_edges() == before.n_edges());
    CHECK(m.n_verts() == before.n_verts());
    CHECK(m.tet_capacity() == m.n_tets());
    CHECK_FALSE(m.tet_free.valid());
    // every live element has an image, corners keep their order and charts, edges their ends
    for (std::uint32_t t = 0; t < before.tet_capacity(); ++t) {
        CAPTURE(t);
        if (!before.alive(Tet{t})) {
            CHECK_FALSE(c.tet[t].valid());
            continue;
        }
        const Tet n = c.tet[t];
        REQUIRE(m.alive(n));
        for (int i = 0; i < 4; ++i) {
            CHECK(m.vert(n, i) == c.vert[before.vert(Tet{t}, i).v]);
            CHECK(m.tet_uvw[4 * n.v + i] == before.tet_uvw[4 * t + i]);
        }
        for (int k = 0; k < 6; ++k) {
            const Edge oe = before.edge(Tet{t}, k), ne = m.edge(n, k);
            CHECK(ne == c.edge[oe.v]);
            const Vert a = c.vert[before.edge_v(oe, 0).v], b = c.vert[before.edge_v(oe, 1).v];
            CHECK(((m.edge_v(ne, 0) == a && m.edge_v(ne, 1) == b) || (m.edge_v(ne, 0) == b && m.edge_v(ne, 1) == a)));
        }
        for (int lf = 0; lf < 4; ++lf) {
            const HalfFace o = before.opp(hf(Tet{t}, lf));
            CHECK(m.opp(hf(n, lf)) == (o.valid() ? c.half_face(o) : HalfFace{}));
        }
    }
    for (std::uint32_t v = 0; v < before.vert_capacity(); ++v)
        if (before.alive(Vert{v})) CHECK(m.pos(c.vert[v]) == before.pos(Vert{v}));
    // the point of it: face neighbours end up near each other in the store
    const double gap_raw = mean_neighbour_gap(raw), gap_sorted = mean_neighbour_gap(m);
    MESSAGE("mean face-neighbour id gap: TetGen order " << gap_raw << ", Hilbert order " << gap_sorted);
    CHECK(gap_sorted < 0.5 * gap_raw);
    // tetgen_shape's default is this sort applied to TetGen's output (deterministic)
    TetMesh raw2 = raw;
    (void)spatial_sort(raw2);
    const TetMesh dflt = synth::tetgen_shape({synth::Shape::ball, 2000});
    CHECK(dflt.tet_vert == raw2.tet_vert);
    CHECK(dflt.tet_adj == raw2.tet_adj);
}
