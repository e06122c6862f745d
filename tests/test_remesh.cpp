// engine/mesh flips (2-3 face swap, 3-2 edge removal) and engine/remesh on collapsed generated models.
#include <doctest/doctest.h>

#include <cmath>
#include <map>

#include "check/check_embedding.hpp"
#include "check/check_topology.hpp"
#include "collapse/collapse.hpp"
#include "core/str.hpp"
#include "mesh/ops.hpp"
#include "mesh_compare.hpp"
#include "fixtures.hpp"
#include "quantize/check_quantization.hpp"
#include "remesh/remesh.hpp"
#include "synth/tmesh_gen.hpp"

using namespace hexc;

namespace {

using testing::counts;
using testing::Counts;
using testing::identical;

/// Two tets on the face (0, 1, 2); the segment between the apexes 3 and 4 crosses it at (x, y, 0).
TetMesh two_tets(double x = 0.3, double y = 0.3) {
    const std::vector<Vec3> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {x, y, 1}, {x, y, -1}};
    const std::vector<std::array<std::uint32_t, 4>> t = {{0, 1, 2, 3}, {0, 2, 1, 4}};
    return TetMesh::from_arrays(p, t);
}

/// The interior half-face of two_tets (face 3 of tet 0 is (0, 2, 1)).
HalfFace shared_face(const TetMesh& m) {
    for (int lf = 0; lf < 4; ++lf)
        if (!m.is_boundary(hf(Tet{0}, lf))) return hf(Tet{0}, lf);
    return HalfFace{};
}

double total_volume6(const TetMesh& m) {
    double v = 0;
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t)
        if (m.alive(Tet{t})) v += m.volume6(Tet{t});
    return v;
}

/// Live tets whose smallest dihedral angle is below `deg`.
std::uint32_t below(const TetMesh& m, double deg) {
    std::uint32_t n = 0;
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t) {
        const Tet x{t};
        if (m.alive(x) && remesh::min_dihedral(m.pos(m.vert(x, 0)), m.pos(m.vert(x, 1)), m.pos(m.vert(x, 2)), m.pos(m.vert(x, 3))) < deg) ++n;
    }
    return n;
}

/// A generated model whose zero elements were collapsed (the start of fuzz_collapse), or null when the
/// collapse stopped.
synth::GeneratedTMesh collapsed_model(synth::Domain d, std::uint32_t blocks, std::uint64_t seed) {
    synth::TMeshOptions o;
    o.domain = d;
    o.blocks = blocks;
    o.target_tets = 600;
    o.seed = seed;
    o.conforming = true;
    synth::GeneratedTMesh g = synth::generate_tmesh(o);
    synth::random_quantization(g.info, g.model->cx, seed, 0.4);
    collapse::CollapseStats cs;
    // NODEARCPATCHSHIFT everywhere: the slivers its refinement leaves are what the remesher is tested on
    // (with node merges, 2026-12-22, L seed 5 comes out with 115 tets below 10° and 150 remesh operations
    // end at 119 — relocations trade a few; issue 10)
    collapse::CollapseOptions opt;
    opt.node_merge = false;
    opt.patch_merge = false;
    const auto r = collapse::collapse_zeros(g.model->cx, &g.model->mesh, &g.model->emb, opt, cs);
    REQUIRE_MESSAGE(r.ok, r.error);
    return g;
}

}  // namespace

TEST_CASE("flip_23/two tets become three around the new edge: V5 E10 F9 T3, volume and charts kept") {
    TetMesh m = two_tets();
    const double vol = total_volume6(m);
    REQUIRE(counts(m) == Counts{5, 9, 7, 2});
    const auto r = flip_23(m, shared_face(m));
    REQUIRE(r.ok());
    CHECK(r.n_tets == 3);
    CHECK(counts(m) == Counts{5, 10, 9, 3});
    CHECK(first_violation(check_topology(m)) == "");
    CHECK(total_volume6(m) == doctest::Approx(vol));
    CHECK(m.find_edge(Vert{3}, Vert{4}) == r.edge);
    for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 4; ++k) CHECK(m.tet_uvw[4 * r.tets[i].v + k] == m.pos(m.vert(r.tets[i], k)));
    SUBCASE("and the 3-2 flip of the new edge brings back two tets: V5 E9 F7 T2") {
        const auto s = flip_32(m, r.edge);
        REQUIRE(s.ok());
        CHECK(s.n_tets == 2);
        CHECK(counts(m) == Counts{5, 9, 7, 2});
        CHECK(first_violation(check_topology(m)) == "");
        CHECK(total_volume6(m) == doctest::Approx(vol));
        CHECK(!m.find_edge(Vert{3}, Vert{4}).valid());
    }
}

TEST_CASE("flip_23/refusals leave the mesh bit-identical") {
    SUBCASE("the apex segment misses the face: a new tet would invert") {
        TetMesh m = two_tets(0.8, 0.8);
        const TetMesh before = m;
        CHECK(can_flip_23(m, shared_face(m)) == Refusal::degenerate_result);
        CHECK(flip_23(m, shared_face(m)).why == Refusal::degenerate_result);
        CHECK(identical(m, before));
    }
    SUBCASE("the segment meets the face's edge: a new tet would be flat") {
        TetMesh m = two_tets(0.5, 0.5);
        const TetMesh before = m;
        CHECK(flip_23(m, shared_face(m)).why == Refusal::degenerate_result);
        CHECK(identical(m, before));
    }
    SUBCASE("a boundary face") {
        TetMesh m = two_tets();
        const TetMesh before = m;
        HalfFace b;
        for (int lf = 0; lf < 4 && !b.valid(); ++lf)
            if (m.is_boundary(hf(Tet{0}, lf))) b = hf(Tet{0}, lf);
        CHECK(flip_23(m, b).why == Refusal::not_flippable);
        CHECK(identical(m, before));
    }
    SUBCASE("charts that differ across the face") {
        TetMesh m = two_tets();
        m.tet_uvw[4 * 1 + 0] += Vec3(0.01, 0, 0);  // tet 1's corner 0 is vertex 0, shared with tet 0
        const TetMesh before = m;
        CHECK(flip_23(m, shared_face(m)).why == Refusal::chart_mismatch);
        CHECK(identical(m, before));
    }
    SUBCASE("a listener's veto") {
        struct Veto final : MeshListener {
            int asked = 0;
            void on_change(const TetMesh&, const MeshDelta&) override {}
            void on_compact(const TetMesh&, const Compaction&) override {}
            bool allow_flip(const TetMesh&, std::span<const Tet> tets, Edge removed) override {
                ++asked;
                return tets.size() != 2 || removed.valid();
            }
        } veto;
        TetMesh m = two_tets();
        m.listener = &veto;
        const TetMesh before = m;
        CHECK(flip_23(m, shared_face(m)).why == Refusal::vetoed);
        CHECK(veto.asked == 1);
        CHECK(identical(m, before));
    }
}

TEST_CASE("flip_32/three tets around an interior edge become two: V5 E10 F9 T3 to V5 E9 F7 T2") {
    TetMesh m = fixtures::edge_ring(3);
    const double vol = total_volume6(m);
    REQUIRE(counts(m) == Counts{5, 10, 9, 3});
    const Edge e = m.find_edge(Vert{0}, Vert{1});
    const auto r = flip_32(m, e);
    REQUIRE(r.ok());
    CHECK(counts(m) == Counts{5, 9, 7, 2});
    CHECK(first_violation(check_topology(m)) == "");
    CHECK(total_volume6(m) == doctest::Approx(vol));
    CHECK(!m.alive(e));
    CHECK(flip_32(m, m.find_edge(Vert{2}, Vert{3})).why == Refusal::not_flippable);  // a boundary edge now
}

TEST_CASE("flip_32/refusals leave the mesh bit-identical") {
    TetMesh m = two_tets();
    const auto r = flip_23(m, shared_face(m));
    REQUIRE(r.ok());
    SUBCASE("an edge whose ring is not three tets (a boundary edge)") {
        const TetMesh before = m;
        const Edge e = m.find_edge(Vert{0}, Vert{1});
        CHECK(flip_32(m, e).why == Refusal::not_flippable);
        CHECK(identical(m, before));
    }
    SUBCASE("charts that differ between the ring tets") {
        std::vector<RingTet> ring;
        m.edge_ring(r.edge, ring);
        REQUIRE(ring.size() == 3);
        m.tet_uvw[4 * ring[1].t.v + ring[1].la] += Vec3(0, 0.01, 0);
        const TetMesh before = m;
        CHECK(flip_32(m, r.edge).why == Refusal::chart_mismatch);
        CHECK(identical(m, before));
    }
}

TEST_CASE("flip_32/a ring triangle that does not separate the edge's ends is refused") {
    // edge (0, 1) on the z axis, its three ring vertices above both ends
    const double s3 = std::sqrt(3.0) / 2;
    const std::vector<Vec3> p = {{0, 0, 0}, {0, 0, 1}, {1, 0, 2}, {-0.5, s3, 2}, {-0.5, -s3, 2}};
    const std::vector<std::array<std::uint32_t, 4>> t = {{0, 1, 2, 3}, {0, 1, 3, 4}, {0, 1, 4, 2}};
    TetMesh m = TetMesh::from_arrays(p, t, {}, OrientationPolicy::fix);
    REQUIRE(first_violation(check_topology(m)) == "");
    const Edge e = m.find_edge(Vert{0}, Vert{1});
    REQUIRE(!m.is_boundary(e));
    const TetMesh before = m;
    CHECK(can_flip_32(m, e) == Refusal::degenerate_result);
    CHECK(flip_32(m, e).why == Refusal::degenerate_result);
    CHECK(identical(m, before));
}

TEST_CASE("remesh/a collapsed generated model: the minimum never drops, both checkers pass after every operation, fewer tets below 10 degrees without splits") {
    for (const auto& [d, seed] : {std::pair{synth::Domain::box, 3}, std::pair{synth::Domain::L, 5}})
        for (const bool split : {false, true}) {
            CAPTURE(synth::to_string(d));
            CAPTURE(split);
            auto g = collapsed_model(d, 8, seed);
            Model& md = *g.model;
            REQUIRE(first_violation(check_embedding(md.mesh, md.emb)) == "");
            const std::uint64_t hexes = hex_count(md.cx);
            const std::uint32_t slivers = below(md.mesh, 10);
            remesh::RemeshOptions opt;
            opt.target_min_dihedral = 10;
            opt.split = split;
            opt.max_ops = 150;  // both checkers after every operation cost O(mesh) each: keep the test cheap
            std::uint64_t checked = 0;
            std::string failure;
            opt.after_op = [&](const char* what) {
                ++checked;
                if (!failure.empty()) return;
                auto v = check_topology(md.mesh);
                if (v.empty()) v = check_embedding(md.mesh, md.emb);
                if (!v.empty()) failure = str("after ", what, " #", checked, ": ", first_violation(v));
            };
            const auto st = remesh::remesh(md.mesh, md.emb, opt);
            CHECK(failure == "");
            // a split that moves its new vertex off the midpoint reports two operations (split, relocate)
            CHECK(checked == st.ops());
            CHECK(st.ops() > 0);
            // the worst tet may be locked by the cells around it (all corners on patches, arcs and nodes), so the
            // minimum need not rise; it must not drop, nor the minimum face angle
            CHECK(st.after.min_dihedral >= st.before.min_dihedral);
            CHECK(st.after.min_face_angle >= std::min(st.before.min_face_angle, opt.target_min_dihedral));
            // relocations, flips and collapses leave fewer tets below the target; a split may trade one tet for
            // several better ones still below it (the worst angle is what it raises)
            if (!split) CHECK(below(md.mesh, 10) < slivers);
            CHECK(hex_count(md.cx) == hexes);
            for (std::uint32_t t = 0; t < md.mesh.tet_capacity(); ++t) {
                if (!md.mesh.alive(Tet{t})) continue;
                const Vec3* u = &md.mesh.tet_uvw[4 * t];
                REQUIRE(orient3d(u[0], u[1], u[2], u[3]) > 0);
            }
            MESSAGE(str(synth::to_string(d), split ? " with" : " without", " splits: min dihedral ", st.before.min_dihedral,
                        " -> ", st.after.min_dihedral, ", ", st.relocations, " relocations, ", st.flips_23, "+", st.flips_32,
                        " flips, ", st.collapses, " collapses, ", st.splits, " splits (", st.split_moves, " moved); tets ",
                        st.before.tets, " -> ", st.after.tets, "; below 10° ", slivers, " -> ", below(md.mesh, 10)));
        }
}

TEST_CASE("remesh/relocation keeps a patch vertex on its patch's iso-plane and an arc vertex on its arc") {
    auto g = collapsed_model(synth::Domain::box, 12, 7);
    Model& md = *g.model;
    TetMesh& m = md.mesh;
    // every corner's chart coordinates and position before
    std::map<std::uint32_t, Vec3> uvw0, pos0;
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t)
        if (m.alive(Tet{t}))
            for (int i = 0; i < 4; ++i) uvw0.emplace(m.vert(Tet{t}, i).v, m.tet_uvw[4 * t + i]);
    for (std::uint32_t v = 0; v < m.vert_capacity(); ++v)
        if (m.alive(Vert{v})) pos0[v] = m.pos(Vert{v});
    remesh::RemeshOptions opt;
    opt.target_min_dihedral = 10;
    opt.flip = opt.collapse = opt.split = false;
    const auto st = remesh::remesh(m, md.emb, opt);
    REQUIRE(st.relocations > 0);
    CHECK(first_violation(check_embedding(m, md.emb)) == "");
    int moved_patch = 0, moved_arc = 0, moved_node = 0;
    for (const auto& [v, p] : pos0) {
        if (m.pos(Vert{v}) == p) continue;
        const Vert x{v};
        std::vector<Tet> star;
        m.vert_star(x, star);
        const Vec3 w = m.tet_uvw[4 * star[0].v + m.local_vert(star[0], x)], w0 = uvw0[v];
        int kept = 0;
        for (int k = 0; k < 3; ++k) kept += std::abs(w[k] - w0[k]) <= 1e-9 * (1 + std::abs(w0[k]));
        if (md.emb.node_of(x).valid()) {
            ++moved_node;
        } else if (md.emb.on_arc(x)) {
            ++moved_arc;
            CHECK(kept >= 2);  // an arc is an iso-line: two coordinates constant
        } else if (md.emb.on_patch(x)) {
            ++moved_patch;
            CHECK(kept >= 1);  // a patch is an iso-plane
        }
    }
    CHECK(moved_node == 0);
    CHECK(moved_patch > 0);
    CHECK(moved_arc > 0);
    MESSAGE(str(moved_patch, " patch and ", moved_arc, " arc vertices moved; min dihedral ", st.before.min_dihedral, " -> ",
                st.after.min_dihedral));
}

TEST_CASE("remesh/deterministic") {
    auto a = collapsed_model(synth::Domain::box, 10, 11);
    auto b = collapsed_model(synth::Domain::box, 10, 11);
    const auto sa = remesh::remesh(a.model->mesh, a.model->emb);
    const auto sb = remesh::remesh(b.model->mesh, b.model->emb);
    CHECK(sa.ops() == sb.ops());
    CHECK(a.model->mesh.vert_pos == b.model->mesh.vert_pos);
    CHECK(a.model->mesh.tet_vert == b.model->mesh.tet_vert);
}


TEST_CASE("remesh/split-then-relocate: the new vertices move off the midpoint inside their cells, both checkers pass, the minimum never drops") {
    auto g = collapsed_model(synth::Domain::L, 8, 5);
    Model& md = *g.model;
    TetMesh& m = md.mesh;
    const std::vector<std::uint32_t> gen0 = m.vert_gen;  // a split may reuse a freed slot: new = other generation
    remesh::RemeshOptions opt;
    opt.target_min_dihedral = 10;
    opt.flip = opt.collapse = false;  // relocations and splits only
    opt.max_ops = 120;
    std::string failure;
    opt.after_op = [&](const char* what) {
        if (!failure.empty()) return;
        auto v = check_topology(m);
        if (v.empty()) v = check_embedding(m, md.emb);
        if (!v.empty()) failure = str("after ", what, ": ", first_violation(v));
    };
    const auto st = remesh::remesh(m, md.emb, opt);
    CHECK(failure == "");
    REQUIRE(st.split_moves > 0);
    CHECK(st.split_moves <= st.splits);
    CHECK(st.after.min_dihedral >= st.before.min_dihedral);
    CHECK(st.after.min_face_angle >= std::min(st.before.min_face_angle, opt.target_min_dihedral));
    // every new vertex is a split's (no flips or collapses ran), never a node, and strictly inside the
    // chart-positive star it was planned in (every tet positive in XYZ and in its chart)
    int fresh = 0, on_patch = 0, inside = 0;
    std::vector<Tet> star;
    for (std::uint32_t v = 0; v < m.vert_capacity(); ++v) {
        const Vert x{v};
        if (!m.alive(x) || (v < gen0.size() && gen0[v] == m.vert_gen[v])) continue;
        ++fresh;
        CHECK_FALSE(md.emb.node_of(x).valid());
        (md.emb.on_patch(x) ? on_patch : inside) += 1;
        m.vert_star(x, star);
        for (const Tet t : star) {
            const Vec3* u = &m.tet_uvw[4 * t.v];
            CHECK(orient3d(m.pos(m.vert(t, 0)), m.pos(m.vert(t, 1)), m.pos(m.vert(t, 2)), m.pos(m.vert(t, 3))) > 0);
            CHECK(orient3d(u[0], u[1], u[2], u[3]) > 0);
        }
    }
    CHECK(fresh == int(st.splits));
    MESSAGE(str(st.splits, " splits (", st.split_moves, " moved): new vertices ", on_patch, " on patches, ", inside,
                " inside blocks; min dihedral ", st.before.min_dihedral, " -> ", st.after.min_dihedral));
}
