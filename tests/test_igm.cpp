/// engine/igm: the blockwise integer-grid map on generated T-meshes (zero-free random quantizations) and
/// the untangler on a hand-made inverted mesh.
#include <doctest/doctest.h>

#include <algorithm>
#include <string>

#include "core/str.hpp"
#include "igm/igm.hpp"
#include "synth/tmesh_gen.hpp"

using namespace hexc;

namespace {

synth::GeneratedTMesh generated(std::uint32_t blocks, synth::Domain domain, std::uint64_t seed, bool features,
                                std::uint32_t tets = 2500) {
    synth::TMeshOptions o;
    o.blocks = blocks;
    o.domain = domain;
    o.seed = seed;
    o.features = features;
    o.target_tets = tets;
    synth::GeneratedTMesh g = synth::generate_tmesh(o);
    synth::random_quantization(g.info, g.model->cx, seed + 17, 0.0);
    return g;
}

/// The block's extent along an axis, summed over its frame's lowest edge of that axis (independent of the
/// BFS in compute_igm).
std::int64_t frame_extent(const Complex& cx, Block b, int axis) {
    std::int64_t s = 0;
    for (const HalfArc h : cx.block_frame[b.v].edge_arcs[block_edge_index(axis, false, false)]) s += cx.arc_length[h.arc().v];
    return s;
}

}  // namespace

TEST_CASE("igm/generated models map bijectively into their cuboids") {
    struct Case {
        const char* name;
        std::uint32_t blocks;
        synth::Domain domain;
        std::uint64_t seed;
        bool features;
    };
    for (const Case c : {Case{"cube", 1, synth::Domain::box, 1, false}, Case{"L", 3, synth::Domain::L, 2, false},
                         Case{"multi-block", 14, synth::Domain::box, 5, true},
                         Case{"frame", 12, synth::Domain::frame, 7, false}}) {
        const std::string name = c.name;
        CAPTURE(name);
        auto g = generated(c.blocks, c.domain, c.seed, c.features);
        const Model& md = *g.model;
        const igm::IntegerGridMap map = igm::compute_igm(md.mesh, md.emb, md.cx);
        REQUIRE(map.blocks.size() == md.cx.n_blocks());
        const igm::Degeneracies deg = igm::forced_degeneracies(md.mesh, md.emb, md.cx);
        MESSAGE(str(name, ": forced degeneracies: ", deg.edges.size(), " edges, ", deg.tets.size(), " tets; splits ", map.splits));
        CHECK(map.splits >= deg.edges.size() + deg.faces.size() + deg.tets.size());
        for (std::uint32_t b = 0; b < md.cx.n_blocks(); ++b) {
            CAPTURE(b);
            const igm::BlockMap& bm = map.blocks[b];
            for (int k = 0; k < 3; ++k) CHECK(bm.size[k] == frame_extent(md.cx, Block{b}, k));
            CHECK(bm.bijective());
            CHECK(igm::count_inverted(bm.igm, bm.tets) == 0);
            // every vertex inside the cuboid; boundary vertices exactly on its sides
            for (std::size_t i = 0; i < bm.igm.size(); ++i)
                for (int k = 0; k < 3; ++k) {
                    CHECK(bm.igm[i][k] >= 0);
                    CHECK(bm.igm[i][k] <= double(bm.size[k]));
                }
        }
        for (const auto& pm : map.patches) CHECK(pm.inverted == 0);
        CHECK(map.bijective_blocks_percent() == 100.0);
    }
}

TEST_CASE("igm/the patch maps stitch: shared vertices agree through each block's side map") {
    auto g = generated(10, synth::Domain::U, 3, false);
    const Model& md = *g.model;
    const igm::IntegerGridMap map = igm::compute_igm(md.mesh, md.emb, md.cx);
    std::uint32_t checked = 0;
    for (std::uint32_t p = 0; p < md.cx.n_patches(); ++p) {
        if (md.cx.is_boundary(Patch{p})) continue;
        const igm::PatchMap& pm = map.patches[p];
        for (int s = 0; s < 2; ++s) {
            const igm::BlockMap& bm = map.blocks[md.cx.patch_block[p][s].v];
            const auto sm = std::find_if(bm.sides.begin(), bm.sides.end(), [&](const auto& x) { return x.patch.v == p; });
            REQUIRE(sm != bm.sides.end());
            for (std::size_t i = 0; i < pm.verts.size(); ++i) {
                const auto it = std::lower_bound(bm.verts.begin(), bm.verts.end(), pm.verts[i]);
                REQUIRE(it != bm.verts.end());
                const Vec3 x = bm.igm[static_cast<std::size_t>(it - bm.verts.begin())];
                Vec3 want = Vec3::Zero();
                for (int k = 0; k < 3; ++k)
                    want[k] = double(sm->origin[k]) + pm.st[i].x() * double(sm->es[k]) + pm.st[i].y() * double(sm->et[k]);
                CHECK((x - want).norm() < 1e-9);
                ++checked;
            }
        }
    }
    CHECK(checked > 0);
}

TEST_CASE("igm/results do not depend on the thread count") {
    auto g = generated(9, synth::Domain::box, 11, false);
    const Model& md = *g.model;
    igm::IgmOptions one, two;
    one.threads = 1;
    two.threads = 2;
    const auto a = igm::compute_igm(md.mesh, md.emb, md.cx, one), b = igm::compute_igm(md.mesh, md.emb, md.cx, two);
    REQUIRE(a.blocks.size() == b.blocks.size());
    for (std::size_t i = 0; i < a.blocks.size(); ++i) {
        CHECK(a.blocks[i].igm == b.blocks[i].igm);  // bitwise
        CHECK(a.blocks[i].inverted_tutte == b.blocks[i].inverted_tutte);
    }
}

TEST_CASE("igm/zero elements and missing lengths are refused") {
    auto g = generated(8, synth::Domain::box, 4, false);
    Model& md = *g.model;
    synth::random_quantization(g.info, md.cx, 99, 0.6);
    REQUIRE(igm::zero_arcs(md.cx) > 0);
    CHECK_THROWS_AS(igm::compute_igm(md.mesh, md.emb, md.cx), std::invalid_argument);
    try {
        (void)igm::compute_igm(md.mesh, md.emb, md.cx);
    } catch (const std::invalid_argument& e) {
        CHECK(std::string(e.what()).find("zero elements present") != std::string::npos);
    }
    md.cx.arc_length[2] = Complex::kUnset;
    CHECK_THROWS_WITH_AS((void)igm::zero_arcs(md.cx), "igm: arc 2 has no length: a quantization is needed",
                         std::invalid_argument);
}

TEST_CASE("igm/an inconsistent quantization names the patch or block") {
    auto g = generated(6, synth::Domain::box, 8, false);
    Model& md = *g.model;
    // lengthen one arc only: the patches and blocks along it no longer have equal opposite sides
    md.cx.arc_length[0] += 1;
    std::string what;
    try {
        (void)igm::compute_igm(md.mesh, md.emb, md.cx);
    } catch (const std::runtime_error& e) {
        what = e.what();
    }
    CAPTURE(what);
    CHECK((what.starts_with("igm: patch ") || what.starts_with("igm: block ")));
    CHECK(what.find("the quantization is invalid") != std::string::npos);
}

TEST_CASE("igm/untangle repairs an inverted Kuhn cube and keeps the boundary") {
    // a 2x2x2 grid of Kuhn cubes: 27 vertices, only the centre is free; push it far out of its star
    std::vector<Vec3> x;
    for (int k = 0; k <= 2; ++k)
        for (int j = 0; j <= 2; ++j)
            for (int i = 0; i <= 2; ++i) x.emplace_back(i, j, k);
    auto vid = [](int i, int j, int k) { return static_cast<std::uint32_t>((k * 3 + j) * 3 + i); };
    std::vector<std::array<std::uint32_t, 4>> tets;
    for (int k = 0; k < 2; ++k)
        for (int j = 0; j < 2; ++j)
            for (int i = 0; i < 2; ++i) {
                auto c = [&](int a, int b, int d) { return vid(i + a, j + b, k + d); };
                const std::array<std::array<std::uint32_t, 2>, 6> mid{{{c(1, 0, 0), c(1, 1, 0)}, {c(1, 1, 0), c(0, 1, 0)},
                                                                      {c(0, 1, 0), c(0, 1, 1)}, {c(0, 1, 1), c(0, 0, 1)},
                                                                      {c(0, 0, 1), c(1, 0, 1)}, {c(1, 0, 1), c(1, 0, 0)}}};
                for (const auto& q : mid) tets.push_back({c(0, 0, 0), q[0], q[1], c(1, 1, 1)});
            }
    std::vector<std::array<Vec3, 4>> ref;
    for (auto& q : tets) {
        if (orient3d(x[q[0]], x[q[1]], x[q[2]], x[q[3]]) < 0) std::swap(q[2], q[3]);
        ref.push_back({x[q[0]], x[q[1]], x[q[2]], x[q[3]]});
    }
    REQUIRE(igm::count_inverted(x, tets) == 0);
    std::vector<std::uint8_t> fixed(x.size(), 1);
    fixed[vid(1, 1, 1)] = 0;
    const auto before = x;
    x[vid(1, 1, 1)] = Vec3(1.95, 0.05, 1.9);
    REQUIRE(igm::count_inverted(x, tets) > 0);
    const std::uint32_t rounds = igm::untangle(x, tets, ref, fixed, {});
    CHECK(rounds >= 1);
    CHECK(igm::count_inverted(x, tets) == 0);
    for (std::size_t i = 0; i < x.size(); ++i)
        if (fixed[i]) CHECK(x[i] == before[i]);
    CHECK((x[vid(1, 1, 1)] - Vec3(1, 1, 1)).norm() < 0.05);  // the energy's minimum is the regular grid
}

namespace {

/// An octahedron's 8 tets around vertex 0 (free, at `centre`), corners ±e_k (fixed), plus — when `hopeless`
/// — a pair of tets sharing the face (a, b, c) with opposite orientations and free apex w: one of the two
/// is inverted wherever w goes, and its reference is 1e-2 the size, so its det J is ~ -1e6.
struct StarCase {
    std::vector<Vec3> x;
    std::vector<std::array<std::uint32_t, 4>> tets;
    std::vector<std::array<Vec3, 4>> ref;
    std::vector<std::uint8_t> fixed;
};
StarCase octahedron_star(const Vec3& centre, bool hopeless) {
    StarCase c;
    c.x = {centre, Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0), Vec3(0, 0, 1), Vec3(0, 0, -1)};
    c.fixed = {0, 1, 1, 1, 1, 1, 1};
    for (const std::uint32_t i : {1u, 2u})
        for (const std::uint32_t j : {3u, 4u})
            for (const std::uint32_t k : {5u, 6u}) {
                std::array<std::uint32_t, 4> q{0, i, j, k};
                if (orient3d(Vec3::Zero(), c.x[i], c.x[j], c.x[k]) < 0) std::swap(q[2], q[3]);
                c.tets.push_back(q);
                c.ref.push_back({Vec3::Zero(), c.x[q[1]], c.x[q[2]], c.x[q[3]]});
            }
    if (hopeless) {
        const std::uint32_t a = 7, b = 8, cc = 9, w = 10;
        c.x.insert(c.x.end(), {Vec3(10, 0, 0), Vec3(11, 0, 0), Vec3(10, 1, 0), Vec3(10.2, 0.2, 1)});
        c.fixed.insert(c.fixed.end(), {1, 1, 1, 0});
        c.tets.push_back({a, b, cc, w});  // positive: w above the face
        c.ref.push_back({c.x[a], c.x[b], c.x[cc], c.x[w]});
        c.tets.push_back({a, cc, b, w});  // inverted while w is above
        c.ref.push_back({Vec3::Zero(), Vec3(0.01, 0, 0), Vec3(0, 0.01, 0), Vec3(0, 0, 0.01)});
    }
    return c;
}

}  // namespace

TEST_CASE("igm/the vertex sweeps untangle a star on their own, with the rest held") {
    // no L-BFGS round at all: what untangles the octahedron's centre is the vertex phase (local ε and Newton
    // steps, then the Chebyshev centre of the star's half-spaces)
    StarCase c = octahedron_star(Vec3(1.5, 0.3, 0.2), false);
    REQUIRE(igm::count_inverted(c.x, c.tets) > 0);
    igm::IgmOptions o;
    o.max_rounds = 0;
    const auto before = c.x;
    igm::untangle(c.x, c.tets, c.ref, c.fixed, o);
    CHECK(igm::count_inverted(c.x, c.tets) == 0);
    for (std::size_t i = 1; i < c.x.size(); ++i) CHECK(c.x[i] == before[i]);
    o.vertex_rounds = 0;  // and without it nothing moves
    std::vector<Vec3> y = before;
    igm::untangle(y, c.tets, c.ref, c.fixed, o);
    CHECK(y == before);
}

TEST_CASE("igm/a tet the boundary makes hopeless does not keep the untangler from the others") {
    // the block's ε follows its least det J: one tet at det J ~ -1e6 keeps it so large that the energy no
    // longer tells the sign of the others' (s09c_bridge coarsest: 34 of 1083 tets stayed inverted)
    StarCase c = octahedron_star(Vec3(1.5, 0.3, 0.2), true);
    REQUIRE(igm::count_inverted(c.x, c.tets) >= 2);
    igm::untangle(c.x, c.tets, c.ref, c.fixed, {});
    CHECK(igm::count_inverted(c.x, c.tets) == 1);
    CHECK(c.x[0].lpNorm<1>() < 1);  // inside the octahedron
}

TEST_CASE("igm/degeneracies forced by the boundary are split on a copy, and the map is then bijective") {
    // this generated model has a tet whose four boundary vertices the integer map would flatten or invert
    // (a T-junction moved by the quantization); found by the generated-models case above
    auto g = generated(14, synth::Domain::box, 5, true);
    const Model& md = *g.model;
    const igm::Degeneracies deg = igm::forced_degeneracies(md.mesh, md.emb, md.cx);
    REQUIRE_FALSE(deg.empty());
    const std::uint32_t tets = md.mesh.n_tets(), verts = md.mesh.n_verts();
    const igm::IntegerGridMap map = igm::compute_igm(md.mesh, md.emb, md.cx);
    CHECK(map.splits >= deg.edges.size() + deg.faces.size() + deg.tets.size());
    CHECK(md.mesh.n_tets() == tets);  // the caller's model is untouched
    CHECK(md.mesh.n_verts() == verts);
    std::uint32_t mapped_verts = 0;
    for (const auto& bm : map.blocks) {
        CHECK(bm.bijective());
        mapped_verts += static_cast<std::uint32_t>(bm.verts.size());
    }
    CHECK(mapped_verts > 0);
}

namespace {

/// Found by a sweep over generated models: one block of this one keeps an inverted tet whose corners the
/// boundary pins (5 free vertices in 209 tets) until an edge between fixed vertices is split.
auto pinned_block_model() { return generated(35, synth::Domain::frame, 9, true, 6000); }

/// No mesh refinement rounds; with `local`, the block-local stage as by default, else off.
igm::IgmOptions without_refinement(bool local) {
    igm::IgmOptions o;
    o.max_refinements = 0;
    if (!local) o.local_max_inverted = 0;
    return o;
}

}  // namespace

TEST_CASE("igm/a block the untangler leaves inverted is refined at its inverted tets and mapped again") {
    auto g = pinned_block_model();
    const Model& md = *g.model;
    // the block-local stage repairs this block without the mesh (next test): off here, to test the rounds
    igm::IgmOptions no_local;
    no_local.local_max_inverted = 0;
    const igm::IntegerGridMap coarse = igm::compute_igm(md.mesh, md.emb, md.cx, without_refinement(false));
    REQUIRE(coarse.bijective_blocks() < md.cx.n_blocks());
    const igm::IntegerGridMap map = igm::compute_igm(md.mesh, md.emb, md.cx, no_local);
    CHECK(map.bijective_blocks() == md.cx.n_blocks());
    CHECK(map.splits > coarse.splits);
    std::uint32_t refined = 0;
    for (std::size_t b = 0; b < map.blocks.size(); ++b) {
        if (map.blocks[b].refinements == 0) {
            CHECK(map.blocks[b].igm == coarse.blocks[b].igm);  // untouched blocks keep their maps
        } else {
            ++refined;
            CHECK_FALSE(coarse.blocks[b].bijective());
        }
    }
    CHECK(refined >= 1);
}

TEST_CASE("igm/the block-local stage repairs the block the refinement rounds needed, without touching the mesh") {
    // the model of the previous test: without mesh refinement rounds, the stage (Newton around the inverted
    // tets, splits in the block's own tet list) makes every block bijective; the other blocks keep the map
    // they had without it
    auto g = pinned_block_model();
    const Model& md = *g.model;
    const igm::IntegerGridMap before = igm::compute_igm(md.mesh, md.emb, md.cx, without_refinement(false));
    const igm::IntegerGridMap map = igm::compute_igm(md.mesh, md.emb, md.cx, without_refinement(true));
    REQUIRE(before.bijective_blocks() < md.cx.n_blocks());
    CHECK(map.bijective_blocks() == md.cx.n_blocks());
    CHECK(map.splits == before.splits);  // no mesh splits beyond the forced ones
    std::uint32_t local = 0;
    for (std::size_t b = 0; b < map.blocks.size(); ++b) {
        CAPTURE(b);
        const igm::BlockMap& bm = map.blocks[b];
        CHECK(bm.refinements == 0);
        if (before.blocks[b].bijective()) {
            CHECK(bm.igm == before.blocks[b].igm);
            CHECK(bm.local_splits == 0);
        } else {
            ++local;
            CHECK(bm.tets.size() >= before.blocks[b].tets.size());
            CHECK(bm.verts.size() == bm.igm.size());
            for (const auto& q : bm.tets) CHECK(orient3d(bm.xyz[q[0]], bm.xyz[q[1]], bm.xyz[q[2]], bm.xyz[q[3]]) > 0);
        }
    }
    CHECK(local >= 1);
}
