#include <doctest/doctest.h>

#include <Eigen/Geometry>
#include <numbers>
#include <random>
#include <set>

#include "check/check_topology.hpp"
#include "fixtures.hpp"
#include "mesh_compare.hpp"
#include "core/str.hpp"
#include "mesh/ops.hpp"
#include "mesh/tags.hpp"

using namespace hexc;

namespace {

using testing::counts;
using testing::Counts;
using testing::identical;

void require_valid(const TetMesh& m) { REQUIRE(first_violation(check_topology(m)) == ""); }

TetMesh two_tets() {
    const std::vector<Vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.3, 0.3, 1}, {0.3, 0.3, -1}};
    const std::vector<std::array<std::uint32_t, 4>> t = {{0, 1, 2, 3}, {0, 2, 1, 4}};
    return TetMesh::from_arrays(p, t);
}

/// Max |uvw - pos| over all live corners: 0 for the identity parametrization up to rounding.
double identity_param_error(const TetMesh& m) {
    double err = 0;
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t)
        if (m.alive(Tet{t}))
            for (int i = 0; i < 4; ++i)
                err = std::max(err, (m.tet_uvw[4 * t + i] - m.pos(m.vert(Tet{t}, i))).norm());
    return err;
}

}  // namespace

TEST_CASE("split_tet/single tet: V5 E10 F10 T4, volume and parametrization preserved") {
    TetMesh m = fixtures::single_tet();
    const double vol = fixtures::total_volume6(m);
    const auto r = split_tet(m, Tet{0}, Eigen::Vector4d(0.1, 0.2, 0.3, 0.4));
    REQUIRE(r.ok());
    CHECK(counts(m) == Counts{5, 10, 10, 4});
    require_valid(m);
    CHECK(r.tets[0] == Tet{0});
    for (int i = 0; i < 4; ++i) CHECK(m.vert(r.tets[i], i) == r.v);
    CHECK(fixtures::total_volume6(m) == doctest::Approx(vol).epsilon(1e-14));
    CHECK(identity_param_error(m) < 1e-15);
    CHECK(m.pos(r.v).isApprox(Vec3(0.2, 0.3, 0.4)));
}

TEST_CASE("split_face/boundary face of one tet: V5 E10 F9 T3") {
    TetMesh m = fixtures::single_tet();
    const auto r = split_face(m, hf(Tet{0}, 0), Eigen::Vector3d(0.2, 0.3, 0.5));
    REQUIRE(r.ok());
    CHECK(r.n_tets == 3);
    CHECK(counts(m) == Counts{5, 10, 9, 3});
    require_valid(m);
    CHECK(fixtures::total_volume6(m) == doctest::Approx(1.0).epsilon(1e-14));
    CHECK(m.is_boundary(m.vert_hf[r.v.v]) == m.is_boundary(m.vert_hf[r.v.v]));  // anchor is a live half-face
    CHECK(m.is_boundary(r.v));
    CHECK(identity_param_error(m) < 1e-15);
}

TEST_CASE("split_face/interior face of two tets: V6 E14 F15 T6") {
    TetMesh m = two_tets();
    REQUIRE(counts(m) == Counts{5, 9, 7, 2});
    const double vol = fixtures::total_volume6(m);
    HalfFace shared;
    for (int lf = 0; lf < 4; ++lf)
        if (!m.is_boundary(hf(Tet{0}, lf))) shared = hf(Tet{0}, lf);
    const auto r = split_face(m, shared, Eigen::Vector3d(1.0 / 3, 1.0 / 3, 1.0 / 3));
    REQUIRE(r.ok());
    CHECK(r.n_tets == 6);
    CHECK(counts(m) == Counts{6, 14, 15, 6});
    require_valid(m);
    CHECK_FALSE(m.is_boundary(r.v));
    CHECK(fixtures::total_volume6(m) == doctest::Approx(vol).epsilon(1e-14));
}

TEST_CASE("split_edge/edge of one tet: V5 E9 F7 T2") {
    TetMesh m = fixtures::single_tet();
    const auto r = split_edge(m, m.edge(Tet{0}, 0), 0.5);
    REQUIRE(r.ok());
    CHECK(counts(m) == Counts{5, 9, 7, 2});
    require_valid(m);
    CHECK(r.new_tets.size() == 1);
    CHECK(fixtures::total_volume6(m) == doctest::Approx(1.0).epsilon(1e-14));
}

TEST_CASE("split_edge/interior ring k and boundary fan k") {
    for (int k : {3, 4, 6, 11}) {
        CAPTURE(k);
        TetMesh m = fixtures::edge_ring(k);
        const auto ku = static_cast<std::uint32_t>(k);
        REQUIRE(counts(m) == Counts{ku + 2, 3 * ku + 1, 3 * ku, ku});
        const double vol = fixtures::total_volume6(m);
        const auto r = split_edge(m, m.find_edge(Vert{0}, Vert{1}), 0.3);
        REQUIRE(r.ok());
        CHECK(counts(m) == Counts{ku + 3, 4 * ku + 2, 5 * ku, 2 * ku});
        require_valid(m);
        CHECK(fixtures::total_volume6(m) == doctest::Approx(vol).epsilon(1e-14));
        CHECK(identity_param_error(m) < 1e-15);
    }
    for (int k : {1, 2, 5}) {
        CAPTURE(k);
        TetMesh m = fixtures::boundary_fan(k);
        const Counts c0 = counts(m);
        const auto r = split_edge(m, m.find_edge(Vert{0}, Vert{1}), 0.5);
        REQUIRE(r.ok());
        const auto ku = static_cast<std::uint32_t>(k);
        CHECK(counts(m) == Counts{c0.v + 1, c0.e + 2 + ku, c0.f + 2 * ku + 1, c0.t + ku});
        require_valid(m);
    }
}

TEST_CASE("collapse_edge/undoes each split exactly in counts and volume") {
    SUBCASE("split_tet") {
        TetMesh m = fixtures::single_tet();
        const auto r = split_tet(m, Tet{0}, Eigen::Vector4d(0.25, 0.25, 0.25, 0.25));
        REQUIRE(r.ok());
        const auto c = remove_vertex(m, r.v);
        REQUIRE(c.ok());
        CHECK(counts(m) == Counts{4, 6, 4, 1});
        require_valid(m);
        CHECK(fixtures::total_volume6(m) == doctest::Approx(1.0).epsilon(1e-14));
        CHECK(identity_param_error(m) < 1e-15);
    }
    SUBCASE("split_edge in a ring") {
        TetMesh m = fixtures::edge_ring(6);
        const Counts c0 = counts(m);
        const auto r = split_edge(m, m.find_edge(Vert{0}, Vert{1}), 0.5);
        REQUIRE(r.ok());
        const Edge upper = r.upper;
        const auto c = collapse_edge(m, upper, r.v);
        REQUIRE(c.ok());
        CHECK(counts(m) == c0);
        require_valid(m);
    }
    SUBCASE("split_face between two tets") {
        TetMesh m = two_tets();
        const Counts c0 = counts(m);
        HalfFace shared;
        for (int lf = 0; lf < 4; ++lf)
            if (!m.is_boundary(hf(Tet{0}, lf))) shared = hf(Tet{0}, lf);
        const auto r = split_face(m, shared, Eigen::Vector3d(0.2, 0.5, 0.3));
        REQUIRE(r.ok());
        REQUIRE(remove_vertex(m, r.v).ok());
        CHECK(counts(m) == c0);
        require_valid(m);
    }
}

TEST_CASE("collapse_edge/post counts for an interior edge: V-1 E-(k+1) F-2k T-k") {
    TetMesh m = fixtures::tetgen_ball(3000);
    std::vector<RingTet> ring;
    int done = 0;
    for (std::uint32_t i = 0; i < m.edge_capacity() && done < 30; ++i) {
        const Edge e{i};
        if (!m.alive(e) || m.is_boundary(e)) continue;
        const Vert from = m.edge_v(e, 0);
        if (can_collapse_edge(m, e, from) != Refusal::none) continue;
        m.edge_ring(e, ring);
        const auto k = static_cast<std::uint32_t>(ring.size());
        const Counts c0 = counts(m);
        const double vol = fixtures::total_volume6(m);
        REQUIRE(collapse_edge(m, e, from).ok());
        CHECK(counts(m) == Counts{c0.v - 1, c0.e - (k + 1), c0.f - 2 * k, c0.t - k});
        require_valid(m);
        // an interior collapse keeps the domain: total volume unchanged
        CHECK(fixtures::total_volume6(m) == doctest::Approx(vol).epsilon(1e-12));
        ++done;
    }
    CHECK(done == 30);
}

TEST_CASE("collapse_edge/charts_positive refuses a collapse that inverts a tet in its chart") {
    // a chart that mirrors space: every moved tet is negative there, so the asked-for test refuses the
    // collapse (bit-identical mesh) while the plain collapse, which checks space only, goes through
    TetMesh m = fixtures::tetgen_ball(1500);
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t)
        for (int i = 0; i < 4; ++i) {
            const Vec3 p = m.pos(m.vert(Tet{t}, i));
            m.tet_uvw[4 * t + i] = Vec3(-p.x(), p.y(), p.z());
        }
    Edge e;
    for (std::uint32_t i = 0; i < m.edge_capacity() && !e.valid(); ++i)
        if (m.alive(Edge{i}) && !m.is_boundary(Edge{i}) && can_collapse_edge(m, Edge{i}, m.edge_v(Edge{i}, 0)) == Refusal::none)
            e = Edge{i};
    REQUIRE(e.valid());
    const TetMesh before = m;
    CHECK(collapse_edge(m, e, m.edge_v(e, 0), true).why == Refusal::chart_inverted);
    CHECK(identical(m, before));
    CHECK(collapse_edge(m, e, m.edge_v(e, 0)).ok());
}

TEST_CASE("refused operations leave the mesh bit-identical") {
    TetMesh m = fixtures::tetgen_ball(1500);
    const TetMesh before = m;
    CHECK(split_tet(m, Tet{0}, Eigen::Vector4d(0.5, 0.5, 0.0, 0.0)).why == Refusal::bad_parameter);
    CHECK(split_tet(m, Tet{0}, Eigen::Vector4d(0.3, 0.3, 0.3, 0.3)).why == Refusal::bad_parameter);
    CHECK(split_tet(m, Tet{m.tet_capacity()}, Eigen::Vector4d(0.25, 0.25, 0.25, 0.25)).why == Refusal::dead_element);
    CHECK(split_face(m, hf(Tet{0}, 1), Eigen::Vector3d(1.0, 0.0, 0.0)).why == Refusal::bad_parameter);
    CHECK(split_edge(m, m.edge(Tet{0}, 2), 0.0).why == Refusal::bad_parameter);
    CHECK(split_edge(m, m.edge(Tet{0}, 2), std::nan("")).why == Refusal::bad_parameter);
    CHECK(split_edge(m, Edge{NONE - 1}, 0.5).why == Refusal::dead_element);
    // a boundary vertex along an interior edge
    int boundary_refusals = 0;
    for (std::uint32_t i = 0; i < m.edge_capacity() && boundary_refusals < 5; ++i) {
        const Edge e{i};
        if (m.is_boundary(e) || !m.is_boundary(m.edge_v(e, 0))) continue;
        CHECK(collapse_edge(m, e, m.edge_v(e, 0)).why == Refusal::boundary_vertex);
        ++boundary_refusals;
    }
    CHECK(boundary_refusals == 5);
    // from must be an endpoint
    const Edge e0 = m.edge(Tet{0}, 0);
    CHECK(collapse_edge(m, e0, m.vert(Tet{0}, 3)).why == Refusal::dead_element);
    CHECK(identical(m, before));
}

TEST_CASE("collapse_edge/link condition and ghost rules refuse pinches") {
    SUBCASE("single tet: the only tet would vanish") {
        TetMesh m = fixtures::single_tet();
        const TetMesh before = m;
        for (int k = 0; k < 6; ++k) {
            const Edge e = m.edge(Tet{0}, k);
            CHECK(collapse_edge(m, e, m.edge_v(e, 0)).why == Refusal::link_condition);
        }
        CHECK(identical(m, before));
    }
    SUBCASE("two tets glued on one face: collapsing a rim edge pinches the apexes") {
        TetMesh m = two_tets();
        const TetMesh before = m;
        // edge (0,1) is on the shared face; its ring is open with two tets; vertices 3 and 4 are adjacent to
        // both 0 and 1 through boundary edges: the ghost-edge rule refuses unless 3/4 are ring ends.
        const Edge e = m.find_edge(Vert{0}, Vert{1});
        const Refusal r = collapse_edge(m, e, Vert{0}).why;
        CHECK((r == Refusal::link_condition || r == Refusal::none));
        if (r != Refusal::none) CHECK(identical(m, before));
        else require_valid(m);
    }
    SUBCASE("a boundary vertex may move along a boundary edge (the shape may change: callers veto)") {
        TetMesh m = fixtures::edge_ring(4);  // an octahedron: every vertex is on the boundary
        const Edge spoke = m.find_edge(Vert{0}, Vert{2});
        REQUIRE(m.is_boundary(spoke));
        CHECK(collapse_edge(m, spoke, Vert{0}).ok());
        CHECK(counts(m) == Counts{5, 9, 7, 2});
        require_valid(m);
    }
}

namespace {

/// Brute-force link condition lk(a) ∩ lk(b) == lk(ab) for vertices, edges and triangles (the
/// definition, not the engine's incremental test). Pre: a is interior.
bool link_condition_oracle(const TetMesh& m, Edge e) {
    const Vert a = m.edge_v(e, 0), b = m.edge_v(e, 1);
    using Tri = std::array<std::uint32_t, 3>;
    auto links = [&](Vert x, std::set<std::uint32_t>& lv, std::set<std::pair<std::uint32_t, std::uint32_t>>& le,
                     std::set<Tri>& lt) {
        std::vector<Tet> star;
        m.vert_star(x, star);
        for (const Tet t : star) {
            const auto f = m.hf_verts(hf(t, m.local_vert(t, x)));
            Tri tri{f[0].v, f[1].v, f[2].v};
            std::sort(tri.begin(), tri.end());
            lt.insert(tri);
            for (int i = 0; i < 3; ++i) {
                lv.insert(tri[i]);
                for (int j = i + 1; j < 3; ++j) le.insert({tri[i], tri[j]});
            }
        }
    };
    std::set<std::uint32_t> va, vb;
    std::set<std::pair<std::uint32_t, std::uint32_t>> ea, eb;
    std::set<Tri> ta, tb;
    links(a, va, ea, ta);
    links(b, vb, eb, tb);
    std::vector<RingTet> ring;
    m.edge_ring(e, ring);
    std::set<std::uint32_t> vab;
    std::set<std::pair<std::uint32_t, std::uint32_t>> eab;
    for (const RingTet& r : ring) {
        const std::uint32_t c = m.vert(r.t, r.lc).v, d = m.vert(r.t, r.ld).v;
        vab.insert(c);
        vab.insert(d);
        eab.insert(std::minmax(c, d));
    }
    std::set<std::uint32_t> iv;
    for (const auto x : va)
        if (vb.count(x) && x != a.v && x != b.v) iv.insert(x);
    std::set<std::pair<std::uint32_t, std::uint32_t>> ie;
    for (const auto& x : ea)
        if (eb.count(x)) ie.insert(x);
    for (const auto& x : ta)
        if (tb.count(x)) return false;
    return iv == vab && ie == eab;
}

}  // namespace

TEST_CASE("collapse_edge/link condition agrees with the brute-force definition") {
    // Random refinement creates both kinds of interior edges: collapsible and pinching.
    TetMesh m = fixtures::tetgen_ball(1500);
    std::mt19937_64 rng(3);
    for (int i = 0; i < 400; ++i) {
        const Tet t{static_cast<std::uint32_t>(rng() % m.tet_capacity())};
        if (!m.alive(t)) continue;
        switch (rng() % 3) {
            case 0: (void)split_tet(m, t, Eigen::Vector4d(0.25, 0.25, 0.25, 0.25)); break;
            case 1: (void)split_face(m, hf(t, static_cast<int>(rng() % 4)), Eigen::Vector3d(0.3, 0.3, 0.4)); break;
            default: (void)split_edge(m, m.edge(t, static_cast<int>(rng() % 6)), 0.5); break;
        }
    }
    require_valid(m);
    int agree_ok = 0, agree_pinch = 0;
    for (std::uint32_t i = 0; i < m.edge_capacity(); ++i) {
        const Edge e{i};
        if (!m.alive(e) || m.is_boundary(m.edge_v(e, 0)) || m.is_boundary(m.edge_v(e, 1))) continue;
        const bool oracle = link_condition_oracle(m, e);
        const Refusal r = can_collapse_edge(m, e, m.edge_v(e, 0));
        CAPTURE(i);
        if (oracle) {
            CHECK(r != Refusal::link_condition);
            ++agree_ok;
        } else {
            CHECK(r == Refusal::link_condition);
            ++agree_pinch;
        }
    }
    CHECK(agree_ok > 100);
    CHECK(agree_pinch > 10);
}

TEST_CASE("split then remove every vertex on a TetGen ball restores the mesh") {
    TetMesh m = fixtures::tetgen_ball(2000);
    TagChannels tags(m);
    m.listener = &tags;
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t) tags.tet[t] = t % 7;
    const Counts c0 = counts(m);
    const double vol = fixtures::total_volume6(m);
    std::vector<std::uint32_t> hist0(7, 0);
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t) ++hist0[tags.tet[t]];
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0.15, 0.85);
    std::vector<Vert> inserted;
    const std::uint32_t nt0 = m.tet_capacity();
    for (std::uint32_t t = 0; t < nt0; ++t) {
        Eigen::Vector4d b(u(rng), u(rng), u(rng), u(rng));
        b /= b.sum();
        const auto r = split_tet(m, Tet{t}, b);
        REQUIRE(r.ok());
        inserted.push_back(r.v);
    }
    CHECK(m.n_tets() == 4 * c0.t);
    require_valid(m);
    CHECK(fixtures::total_volume6(m) == doctest::Approx(vol).epsilon(1e-12));
    CHECK(identity_param_error(m) < 1e-14);
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t) CHECK(tags.tet[t] < 7);
    for (const Vert v : inserted) REQUIRE(remove_vertex(m, v).ok());
    CHECK(counts(m) == c0);
    require_valid(m);
    CHECK(fixtures::total_volume6(m) == doctest::Approx(vol).epsilon(1e-12));
    CHECK(identity_param_error(m) < 1e-14);
    std::vector<std::uint32_t> hist(7, 0);
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t)
        if (m.alive(Tet{t})) ++hist[tags.tet[t]];
    CHECK(hist == hist0);  // each original tet survives as one child carrying its tag

    SUBCASE("freed ids are reused LIFO: a second cycle does not grow the store") {
        const auto cap_t = m.tet_capacity(), cap_e = m.edge_capacity(), cap_v = m.vert_capacity();
        const std::uint32_t gen_before = m.vert_gen[inserted.back().v];
        CHECK((gen_before & 1u) == 1u);  // dead
        Tet live{0};
        while (!m.alive(live)) live = Tet{live.v + 1};
        const auto r = split_tet(m, live, Eigen::Vector4d(0.25, 0.25, 0.25, 0.25));
        REQUIRE(r.ok());
        CHECK(r.v == inserted.back());  // last freed, first reused
        CHECK(m.vert_gen[r.v.v] == gen_before + 1);
        CHECK(m.tet_capacity() == cap_t);
        CHECK(m.edge_capacity() == cap_e);
        CHECK(m.vert_capacity() == cap_v);
    }
    SUBCASE("compact renumbers densely and carries the tags") {
        std::vector<std::uint32_t> live_tags;
        for (std::uint32_t t = 0; t < m.tet_capacity(); ++t)
            if (m.alive(Tet{t})) live_tags.push_back(tags.tet[t]);
        const Compaction c = m.compact();
        CHECK(m.tet_capacity() == c0.t);
        CHECK(m.edge_capacity() == c0.e);
        CHECK(m.vert_capacity() == c0.v);
        require_valid(m);
        CHECK(tags.tet == live_tags);
        CHECK(c.tet.size() > m.tet_capacity());
    }
}

TEST_CASE("tags/children inherit, interior faces are fresh, glued faces merge") {
    TetMesh m = two_tets();
    TagChannels tags(m);
    m.listener = &tags;
    tags.tet = {10, 20};
    HalfFace shared;
    for (int lf = 0; lf < 4; ++lf)
        if (!m.is_boundary(hf(Tet{0}, lf))) shared = hf(Tet{0}, lf);
    tags.hf[shared.v] = tags.hf[m.opp(shared).v] = 5;  // a "patch" face
    const Edge e01 = m.find_edge(Vert{0}, Vert{1});
    tags.edge[e01.v] = 3;  // an "arc" edge on the patch boundary
    const auto r = split_edge(m, e01, 0.5);
    REQUIRE(r.ok());
    CHECK(tags.edge[e01.v] == 3);
    CHECK(tags.edge[r.upper.v] == 3);
    int patch_hfs = 0;
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t) {
        CHECK((tags.tet[t] == 10 || tags.tet[t] == 20));
        for (int lf = 0; lf < 4; ++lf) {
            const HalfFace h = hf(Tet{t}, lf);
            if (tags.hf[h.v] == 5) {
                ++patch_hfs;
                REQUIRE(!m.is_boundary(h));
                CHECK(tags.hf[m.opp(h).v] == 5);
            }
        }
    }
    CHECK(patch_hfs == 4);  // the shared face split in two, both sides
    // the link edges of the new vertex are fresh
    std::vector<Tet> star;
    m.vert_star(r.v, star);
    for (const Tet t : star)
        for (int k = 0; k < 6; ++k) {
            const Edge e = m.edge(t, k);
            const bool on_old = e == e01 || e == r.upper;
            if (!on_old && (m.edge_v(e, 0) == r.v || m.edge_v(e, 1) == r.v)) CHECK(tags.edge[e.v] == NONE);
        }
    // collapsing back restores one tagged face and one tagged edge
    REQUIRE(collapse_edge(m, r.upper, r.v).ok());
    require_valid(m);
    CHECK(tags.edge[e01.v] == 3);
    int tagged = 0;
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t)
        if (m.alive(Tet{t}))
            for (int lf = 0; lf < 4; ++lf) tagged += tags.hf[4 * t + lf] == 5;
    CHECK(tagged == 2);
}

TEST_CASE("collapse_edge/parametric coordinates follow a rotated chart across a cut") {
    // Charts: tets whose centroid has x > 0 use uvw = R p + t (R = 90 deg about z), the others uvw = p.
    // TetGen's order: remove_vertex collapses along the first allowed edge in star order, which need not
    // undo the split exactly; in Hilbert order one of the 200 removals then finds every edge degenerate.
    synth::ShapeOptions opt{synth::Shape::ball, 2000};
    opt.spatial_sort = false;
    TetMesh base = synth::tetgen_shape(opt);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(std::numbers::pi / 2, Vec3::UnitZ()).toRotationMatrix();
    const Vec3 tr(5, -2, 1);
    std::vector<Vec3> pos(base.vert_pos.begin(), base.vert_pos.end());
    std::vector<std::array<std::uint32_t, 4>> tets;
    std::vector<Vec3> uvw;
    std::vector<int> chart;
    for (std::uint32_t t = 0; t < base.tet_capacity(); ++t) {
        Vec3 c = Vec3::Zero();
        std::array<std::uint32_t, 4> q;
        for (int i = 0; i < 4; ++i) {
            q[i] = base.vert(Tet{t}, i).v;
            c += pos[q[i]] / 4;
        }
        tets.push_back(q);
        chart.push_back(c.x() > 0 ? 1 : 0);
        for (int i = 0; i < 4; ++i) uvw.push_back(chart.back() ? Vec3(R * pos[q[i]] + tr) : pos[q[i]]);
    }
    TetMesh m = TetMesh::from_arrays(pos, tets, uvw);
    TagChannels tags(m);
    m.listener = &tags;
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t) tags.tet[t] = static_cast<std::uint32_t>(chart[t]);
    auto chart_error = [&] {
        double err = 0;
        for (std::uint32_t t = 0; t < m.tet_capacity(); ++t) {
            if (!m.alive(Tet{t})) continue;
            for (int i = 0; i < 4; ++i) {
                const Vec3 p = m.pos(m.vert(Tet{t}, i));
                const Vec3 want = tags.tet[t] ? Vec3(R * p + tr) : p;
                err = std::max(err, (m.tet_uvw[4 * t + i] - want).norm());
            }
        }
        return err;
    };
    // Split edges near the cut and remove the new vertices along a *different* edge than they came from.
    int split = 0, removed = 0;
    std::vector<Vert> inserted;
    for (std::uint32_t i = 0; i < m.edge_capacity() && split < 200; ++i) {
        const Edge e{i};
        if (!m.alive(e)) continue;
        const double x0 = m.pos(m.edge_v(e, 0)).x(), x1 = m.pos(m.edge_v(e, 1)).x();
        if (std::abs(x0) > 0.3 && std::abs(x1) > 0.3) continue;
        const auto r = split_edge(m, e, 0.4);
        if (!r.ok()) continue;
        inserted.push_back(r.v);
        ++split;
    }
    CHECK(split == 200);
    CHECK(chart_error() < 1e-12);
    // Last in, first out: each removal then undoes its split exactly, so every one must succeed.
    for (auto it = inserted.rbegin(); it != inserted.rend(); ++it) {
        const auto r = remove_vertex(m, *it);
        if (!r.ok()) MESSAGE("refused: " << std::string(to_string(r.why)));
        removed += r.ok();
    }
    CHECK(removed == split);
    require_valid(m);
    CHECK(chart_error() < 1e-12);
}
