// engine/collapse/bisect: patch bisection (paper Alg. 3) on generated T-meshes, after the strategy has
// collapsed what it can; dry runs (complex only) and embedded runs.
#include <doctest/doctest.h>

#include <array>
#include <map>
#include <tuple>

#include "check/check_embedding.hpp"
#include "check/check_tmesh.hpp"
#include "collapse/bisect.hpp"
#include "collapse/block_bisect.hpp"
#include "collapse/collapse.hpp"
#include "core/str.hpp"
#include "quantize/check_quantization.hpp"
#include "synth/tmesh_gen.hpp"

using namespace hexc;

namespace {

std::string rules(const std::vector<Violation>& v) {
    std::string s;
    for (const auto& x : v) s += x.rule + ": " + x.detail + "\n";
    return s;
}

constexpr TMeshCheckOptions kDuring{.require_quantization = true, .degenerate = true};

synth::GeneratedTMesh kd_tmesh(std::uint32_t blocks, std::uint64_t seed, double zero_probability = 0.3,
                               synth::Domain domain = synth::Domain::box) {
    synth::TMeshOptions o;
    o.domain = domain;
    o.blocks = blocks;
    o.target_tets = 800;
    o.seed = seed;
    auto g = synth::generate_tmesh(o);
    synth::random_quantization(g.info, g.model->cx, seed, zero_probability);
    return g;
}

/// Calls f on the kd-split T-meshes of the box and the L domain with 8, 12 and 16 blocks, seeds
/// 1..n_seeds (quantized with zeros).
template <class F>
void over_tmeshes(F&& f, std::uint64_t n_seeds = 8) {
    for (const synth::Domain d : {synth::Domain::box, synth::Domain::L})
        for (const std::uint32_t blocks : {8u, 12u, 16u})
            for (std::uint64_t seed = 1; seed <= n_seeds; ++seed) {
                const std::string domain = synth::to_string(d);
                CAPTURE(domain);
                CAPTURE(blocks);
                CAPTURE(seed);
                auto g = kd_tmesh(blocks, seed, 0.3, d);
                f(g);
            }
}

/// The strategy without its own bisections, so these tests reach the quasi-pillow patches themselves.
collapse::CollapseOptions checking_every_step() {
    collapse::CollapseOptions opt;
    opt.check = collapse::CheckMode::every;
    opt.bisect = false;
    return opt;
}

/// The first live patch whose bisection is executable, or invalid.
Patch bisectable(const Complex& cx) {
    for (std::uint32_t p = 0; p < cx.n_patches(); ++p)
        if (collapse::can_bisect_patch(cx, Patch{p}).empty()) return Patch{p};
    return {};
}

/// What one bisection must have done to the complex, beyond the validators: q = {first, c, last}, p lost
/// first and last and gained c (and the split piece), c has length 0 and joins q's corners.
void check_bisection_shape(const Complex& cx, Patch p, std::size_t arcs_before, const collapse::BisectResult& r,
                           const collapse::PatchBisection& plan) {
    REQUIRE(r.new_patch.valid());
    REQUIRE(r.new_arc.valid());
    CHECK(cx.patch_arcs[r.new_patch.v].size() == 3);
    CHECK(cx.patch_arcs[p.v].size() == arcs_before - 2 + 1 + (plan.split != 0 ? 1 : 0));
    CHECK(cx.arc_length[r.new_arc.v] == 0);
    CHECK(cx.patch_block[r.new_patch.v] == cx.patch_block[p.v]);
    CHECK(r.new_node.valid() == (plan.split != 0));
    // q's two arcs at N0 are equally long: the quantized position of the T-junction's opposite point
    const auto& qc = cx.patch_arcs[r.new_patch.v];
    CHECK(cx.arc_length[qc[0].arc().v] == cx.arc_length[qc[2].arc().v]);
    CHECK(cx.arc_length[qc[0].arc().v] == plan.near_length);
    CHECK(qc[1].arc() == r.new_arc);
}

}  // namespace

TEST_CASE("bisect/split_arc_connectivity keeps a valid T-mesh valid (no degeneracy needed)") {
    for (const std::uint64_t seed : {1u, 2u, 3u}) {
        CAPTURE(seed);
        auto g = kd_tmesh(12, seed, 0.0);
        Complex& cx = g.model->cx;
        REQUIRE(check_tmesh(cx, {.require_quantization = true}).empty());
        const std::uint64_t hexes = hex_count(cx);
        int splits = 0;
        for (std::uint32_t a = 0; a < cx.n_arcs() && splits < 10; ++a) {
            if (cx.arc_length[a] < 2) continue;
            const std::size_t patches = cx.arc_patches[a].size();
            const std::int32_t len = cx.arc_length[a];
            const Node far = cx.arc_node[a][1];
            const collapse::ArcSplit s = collapse::split_arc_connectivity(cx, Arc{a}, 1, 0.25);
            ++splits;
            CHECK(cx.arc_node[a][1] == s.node);
            CHECK(cx.arc_node[s.piece.v][0] == s.node);
            CHECK(cx.arc_node[s.piece.v][1] == far);
            CHECK(cx.arc_length[a] == 1);
            CHECK(cx.arc_length[s.piece.v] == len - 1);
            CHECK(cx.arc_patches[s.piece.v].size() == patches);
            CHECK(cx.node_halfarcs[s.node.v].size() == 2);
            const auto v = check_tmesh(cx, {.require_quantization = true});
            REQUIRE_MESSAGE(v.empty(), rules(v));
        }
        CHECK(splits == 10);
        CHECK(hex_count(cx) == hexes);
    }
}

TEST_CASE("bisect/can_bisect_patch refuses what is not an executable quasi-pillow patch") {
    auto g = kd_tmesh(12, 1);
    Complex& cx = g.model->cx;
    // a fresh T-mesh: every patch has four non-empty sides
    for (std::uint32_t p = 0; p < cx.n_patches(); ++p) {
        const std::string why = collapse::can_bisect_patch(cx, Patch{p});
        CHECK_FALSE(why.empty());
    }
    CHECK(collapse::can_bisect_patch(cx, Patch{cx.n_patches()}) == "not a live patch");
}

TEST_CASE(
    "bisect/dry runs: the strategy collapses, every quasi-pillow patch it stops at is bisected, the T-mesh valid after "
    "each") {
    int bisections = 0, finished = 0, runs = 0, splits = 0, skipped = 0;
    over_tmeshes([&](synth::GeneratedTMesh& g) {
        ++runs;
        Complex& cx = g.model->cx;
        REQUIRE(check_quantization(cx).empty());
        const std::uint64_t hexes = hex_count(cx);
        const collapse::CollapseOptions opt = checking_every_step();
        for (int round = 0; round < 500; ++round) {
            collapse::CollapseStats st;
            const collapse::CollapseResult r = collapse::collapse_zeros(cx, nullptr, nullptr, opt, st);
            if (r.ok) {
                ++finished;
                CHECK(check_tmesh(cx, {.after_collapse = true}).empty());
                break;
            }
            if (r.error.find("check_") != std::string::npos) {
                // one of the strategy's own operators broke an invariant (every bisection was checked
                // right after it, below): not this suite's subject, the seed stops. Known case: an arc
                // collapse that joins two nodes on opposite sides of a quasi-pillow patch pinches it, and
                // a later pillow-patch collapse then overlaps (see the report of branch h-bisect).
                MESSAGE("strategy failed after ", round, " bisections: ", r.error);
                ++skipped;
                break;
            }
            const Patch p = bisectable(cx);
            if (!p.valid()) {
                MESSAGE("stopped: ", r.error);
                break;
            }
            const collapse::PatchBisection plan = collapse::plan_patch_bisection(cx, p);
            const std::size_t before = cx.patch_arcs[p.v].size();
            ShiftStats sst;
            DirtyVerts dirty;
            collapse::BisectResult br;
            const std::string why = collapse::bisect_patch(cx, nullptr, nullptr, p, sst, dirty, &br);
            REQUIRE_MESSAGE(why.empty(), why);
            ++bisections;
            splits += plan.split != 0;
            check_bisection_shape(cx, p, before, br, plan);
            const auto v = check_tmesh(cx, kDuring);
            REQUIRE_MESSAGE(v.empty(), rules(v));
            CHECK(hex_count(cx) == hexes);  // a bisection adds no volume and removes none
            CHECK(sst.edge_splits + sst.face_splits == 0);
        }
    });
    MESSAGE("runs ", runs, " (", skipped, " skipped), finished ", finished, ", bisections ", bisections, " (", splits,
            " with an arc split)");
    CHECK(skipped * 2 <= runs);
    CHECK(bisections >= 50);
    CHECK(splits >= 1);
    CHECK(bisections - splits >= 1);  // first arcs of equal length occur too (no arc split)
    CHECK(finished >= 1);
}

TEST_CASE("bisect/a zero arc on a side makes the bisection not executable, and nothing changes") {
    // find a quasi-pillow patch as above, then zero one of its side arcs
    int tried = 0;
    for (const std::uint64_t seed : {1u, 2u, 3u, 4u, 5u, 6u}) {
        auto g = kd_tmesh(16, seed);
        Complex& cx = g.model->cx;
        collapse::CollapseOptions opt;
        opt.check = collapse::CheckMode::off;
        opt.bisect = false;
        collapse::CollapseStats st;
        if (collapse::collapse_zeros(cx, nullptr, nullptr, opt, st).ok) continue;
        const Patch p = bisectable(cx);
        if (!p.valid()) continue;
        const Arc a = cx.patch_arcs[p.v][1].arc();
        cx.arc_length[a.v] = 0;
        const auto before = std::make_tuple(cx.arc_node, cx.patch_arcs, cx.patch_side_begin, cx.arc_length);
        ShiftStats sst;
        DirtyVerts dirty;
        const std::string why = collapse::bisect_patch(cx, nullptr, nullptr, p, sst, dirty);
        CHECK_MESSAGE(why.find("not executable") != std::string::npos, why);
        CHECK(before == std::make_tuple(cx.arc_node, cx.patch_arcs, cx.patch_side_begin, cx.arc_length));
        ++tried;
    }
    CHECK(tried >= 1);
}

TEST_CASE(
    "bisect/embedded: bisections of the quasi-pillow patches the embedded strategy stops at keep the embedding valid") {
    int bisections = 0, runs = 0;
    ShiftStats total;
    over_tmeshes([&](synth::GeneratedTMesh& g) {
        ++runs;
        Model& md = *g.model;
        const collapse::CollapseOptions opt = checking_every_step();
        for (int round = 0; round < 200; ++round) {
            collapse::CollapseStats st;
            const collapse::CollapseResult r = collapse::collapse_zeros(md.cx, &md.mesh, &md.emb, opt, st);
            if (r.ok) break;
            if (r.error.find("check_") != std::string::npos && round == 0) {
                MESSAGE("strategy failed before any bisection: ", r.error);
                break;
            }
            REQUIRE_MESSAGE(r.error.find("check_") == std::string::npos, r.error);
            // an embedded operator the strategy lacks (e.g. the pillow-patch collapse) stops it too:
            // the quasi-pillow patches its arc collapses made are bisected all the same
            const Patch p = bisectable(md.cx);
            if (!p.valid()) {
                MESSAGE("stopped: ", r.error);
                break;
            }
            const collapse::PatchBisection plan = collapse::plan_patch_bisection(md.cx, p);
            const std::size_t before = md.cx.patch_arcs[p.v].size();
            DirtyVerts dirty;
            collapse::BisectResult br;
            const std::string why = collapse::bisect_patch(md.cx, &md.mesh, &md.emb, p, total, dirty, &br);
            REQUIRE_MESSAGE(why.empty(), why);
            ++bisections;
            check_bisection_shape(md.cx, p, before, br, plan);
            const auto tv = check_tmesh(md.cx, kDuring);
            REQUIRE_MESSAGE(tv.empty(), rules(tv));
            const auto ev = check_embedding(md.mesh, md.emb);
            REQUIRE_MESSAGE(ev.empty(), rules(ev));
            // the new arc runs through the patch: its path joins the vertices of its two nodes
            std::vector<Edge> edges;
            std::vector<Vert> verts;
            REQUIRE(md.emb.arc_path(md.mesh, br.new_arc, edges, verts));
            CHECK(verts.front() == md.emb.node_vert(md.cx.arc_node[br.new_arc.v][0]));
            CHECK(verts.back() == md.emb.node_vert(md.cx.arc_node[br.new_arc.v][1]));
            derefine(md.mesh, dirty, total);
            const auto ev2 = check_embedding(md.mesh, md.emb);
            REQUIRE_MESSAGE(ev2.empty(), rules(ev2));
        }
    }, 4);  // 24 models: the embedded runs are the slow ones (CI time)
    MESSAGE("runs ", runs, ", embedded bisections ", bisections, ", refinement splits: edge ", total.edge_splits,
            ", face ", total.face_splits, ", de-refinement collapses ", total.collapses);
    CHECK(bisections >= 10);
    CHECK(total.edge_splits >= 1);  // one-edge arcs split, or patches refined for an interior path
}

// ---- block bisection (Alg. 4, collapse/block_bisect.hpp) ------------------------------------------------

namespace {

/// The first live block whose bisection is executable, or invalid.
Block block_bisectable(const Complex& cx) {
    for (std::uint32_t b = 0; b < cx.n_blocks(); ++b)
        if (collapse::can_bisect_block(cx, Block{b}).empty()) return Block{b};
    return {};
}

/// What one block bisection must have done beyond the validators: the new patch is a zero patch between
/// b and the new block, bounded by the two lines of the cycle (two sides empty), and the two parts
/// share b's halfpatches.
void check_block_bisection_shape(const Complex& cx, Block b, const collapse::BlockBisectResult& r) {
    REQUIRE(r.new_patch.valid());
    REQUIRE(r.new_block.valid());
    CHECK(cx.patch_block[r.new_patch.v][0] == b);
    CHECK(cx.patch_block[r.new_patch.v][1] == r.new_block);
    int empty_sides = 0;
    for (int k = 0; k < 4; ++k) empty_sides += cx.patch_side_size(r.new_patch, k) == 0;
    CHECK(empty_sides == 2);
    CHECK((cx.patch_side_length(r.new_patch, 0) == 0 || cx.patch_side_length(r.new_patch, 1) == 0));
    CHECK(cx.block_patches[b.v].size() >= 2);
    CHECK(cx.block_patches[r.new_block.v].size() >= 2);
}

/// Runs the strategy without its bisections on each generated T-mesh and, where it stops, bisects an
/// executable quasi-pillow patch or block itself (the block via bisect_block), checking after each;
/// returns the block bisections made. `embedded`: with the mesh and check_embedding; a block bisection
/// whose embedding cannot be built (the new patch not pulled off the boundary: counted in `failed`)
/// must leave the complex and the embedding valid, and ends that model's run.
/// Models: the box and L domains with 12 and 16 blocks, seeds 1..n_seeds. `node_merge`: the arc
/// collapses' CollapseOptions::node_merge and cheapest_fan, and the pillow-patch collapses' patch_merge.
int drive_block_bisections(bool embedded, std::uint64_t n_seeds, int& finished, int& runs, int& failed,
                           std::map<std::string, int>* surfaces = nullptr, bool node_merge = true) {
    int block_bisections = 0;
    ShiftStats total;
    for (const synth::Domain d : {synth::Domain::box, synth::Domain::L})
        for (const std::uint32_t blocks : {12u, 16u})
            for (std::uint64_t seed = 1; seed <= n_seeds; ++seed) {
                const std::string domain = synth::to_string(d);
                CAPTURE(domain);
                CAPTURE(blocks);
                CAPTURE(seed);
                auto g = kd_tmesh(blocks, seed, 0.4, d);
                Model& md = *g.model;
                ++runs;
                const std::uint64_t hexes = hex_count(md.cx);
                TetMesh* m = embedded ? &md.mesh : nullptr;
                Embedding* emb = embedded ? &md.emb : nullptr;
                for (int round = 0; round < 300; ++round) {
                    collapse::CollapseStats st;
                    collapse::CollapseOptions opt = checking_every_step();
                    opt.node_merge = node_merge;
                    opt.patch_merge = node_merge;
                    opt.cheapest_fan = node_merge;
                    const collapse::CollapseResult r = collapse::collapse_zeros(md.cx, m, emb, opt, st);
                    if (r.ok) {
                        ++finished;
                        break;
                    }
                    REQUIRE_MESSAGE(r.error.find("check_") == std::string::npos, r.error);
                    DirtyVerts dirty;
                    if (const Patch p = bisectable(md.cx); p.valid()) {
                        REQUIRE(collapse::bisect_patch(md.cx, m, emb, p, total, dirty).empty());
                    } else if (const Block b = block_bisectable(md.cx); b.valid()) {
                        collapse::BlockBisectResult br;
                        const std::string why = collapse::bisect_block(md.cx, m, emb, b, total, dirty, &br);
                        if (embedded && why.find("block bisection of") != std::string::npos) {
                            MESSAGE(why);
                            ++failed;
                            REQUIRE(check_tmesh(md.cx, kDuring).empty());
                            REQUIRE(check_embedding(md.mesh, md.emb).empty());
                            break;
                        }
                        REQUIRE_MESSAGE(why.empty(), why);
                        ++block_bisections;
                        if (surfaces) ++(*surfaces)[br.surface];
                        check_block_bisection_shape(md.cx, b, br);
                    } else {
                        MESSAGE("stopped: ", r.error);
                        break;
                    }
                    const auto tv = check_tmesh(md.cx, kDuring);
                    REQUIRE_MESSAGE(tv.empty(), rules(tv));
                    CHECK(hex_count(md.cx) == hexes);
                    if (embedded) {
                        const auto ev = check_embedding(md.mesh, md.emb);
                        REQUIRE_MESSAGE(ev.empty(), rules(ev));
                        derefine(md.mesh, dirty, total);
                        const auto ev2 = check_embedding(md.mesh, md.emb);
                        REQUIRE_MESSAGE(ev2.empty(), rules(ev2));
                    }
                }
            }
    return block_bisections;
}

}  // namespace

TEST_CASE("bisect/block: dry runs, every quasi-pillow block the strategy stops at is bisected, the T-mesh valid after each") {
    int finished = 0, runs = 0, failed = 0;
    const int n = drive_block_bisections(false, 6, finished, runs, failed);
    MESSAGE("runs ", runs, ", finished ", finished, ", block bisections ", n);
    CHECK(n >= 10);
    CHECK(failed == 0);
    CHECK(finished * 4 >= runs * 3);
}

TEST_CASE("bisect/block: embedded, the embedding valid after each block bisection") {
    int finished = 0, runs = 0, failed = 0;
    std::map<std::string, int> surfaces;
    // NODEARCPATCHSHIFT everywhere in its first-fan order: its refinement is what gives box 16 seed 1's
    // cut a handle, and this test keeps the handle tie exercised (with node merges, or with the cheapest
    // fans first, 2026-12-22: 13 bisections, all by a plain minimal cut, all 4 models finish)
    const int n = drive_block_bisections(true, 1, finished, runs, failed, &surfaces, false);
    const int by_cut = surfaces["minimal cut"] + surfaces["minimal cut, handles tied"];
    MESSAGE("runs ", runs, ", finished ", finished, ", block bisections ", n, ", embeddings not found ", failed,
            ", by minimal cut ", surfaces["minimal cut"], ", of them after tying off handles ",
            surfaces["minimal cut, handles tied"], ", collar ", surfaces["collar"], ", sweep ", surfaces["sweep"]);
    // measured 2026-12-21: 13 bisections, 2 of them minimal surfaces with a handle tied off (box 16 blocks
    // seed 1: before, its cut kept a handle, Euler characteristic -1, and the model stopped there), all 4
    // models finish (before the handle ties: 3 of 4); a failure must leave everything valid
    // (drive_block_bisections)
    CHECK(n >= 12);
    CHECK(failed == 0);
    CHECK(finished == runs);
    CHECK(surfaces["minimal cut, handles tied"] >= 1);
    CHECK(by_cut * 10 >= n * 8);
}

// The measurement of the README and DESIGN (24 models, seeds 1..6; ~1 min release, skipped by default):
//   build/release/tests/hexc_tests -tc='*24 models (measurement)*' --no-skip -s
TEST_CASE("bisect/block: embedded, 24 models (measurement)" * doctest::skip()) {
    int finished = 0, runs = 0, failed = 0;
    std::map<std::string, int> surfaces;
    const int n = drive_block_bisections(true, 6, finished, runs, failed, &surfaces);
    MESSAGE("runs ", runs, ", finished ", finished, ", block bisections ", n, ", embeddings not found ", failed,
            ", by minimal cut ", surfaces["minimal cut"], ", of them after tying off handles ",
            surfaces["minimal cut, handles tied"], ", collar ", surfaces["collar"], ", sweep ", surfaces["sweep"]);
    CHECK(failed == 0);
    CHECK(finished == runs);
}

TEST_CASE("bisect/block: refusals name why (not quasi-pillow, zero arc, dead)") {
    auto g = kd_tmesh(12, 3, 0.4);
    Complex& cx = g.model->cx;
    // before any collapse no block is a quasi-pillow block: its four other sides still hold patches
    for (std::uint32_t b = 0; b < cx.n_blocks(); ++b) CHECK_FALSE(collapse::can_bisect_block(cx, Block{b}).empty());
    CHECK(collapse::can_bisect_block(cx, Block{cx.n_blocks()}) == "not a live block");
    collapse::CollapseOptions opt = checking_every_step();
    opt.check = collapse::CheckMode::off;
    int tried = 0;
    for (const std::uint64_t seed : {1u, 2u, 3u, 4u, 5u, 6u}) {
        auto h = kd_tmesh(16, seed, 0.4);
        Complex& c = h.model->cx;
        for (int round = 0; round < 50; ++round) {
            collapse::CollapseStats st;
            if (collapse::collapse_zeros(c, nullptr, nullptr, opt, st).ok) break;
            DirtyVerts dirty;
            ShiftStats sst;
            if (const Patch p = bisectable(c); p.valid()) {
                REQUIRE(collapse::bisect_patch(c, nullptr, nullptr, p, sst, dirty).empty());
                continue;
            }
            const Block b = block_bisectable(c);
            if (!b.valid()) break;
            // a zero arc on the block makes it not executable, and nothing changes
            const Arc a = c.patch_arcs[c.block_patches[b.v][0].patch().v][0].arc();
            const std::int32_t keep = c.arc_length[a.v];
            c.arc_length[a.v] = 0;
            const auto before = std::make_tuple(c.arc_node, c.patch_arcs, c.block_patches);
            const std::string why = collapse::bisect_block(c, nullptr, nullptr, b, sst, dirty);
            CHECK_MESSAGE(why.find("not executable") != std::string::npos, why);
            CHECK(before == std::make_tuple(c.arc_node, c.patch_arcs, c.block_patches));
            c.arc_length[a.v] = keep;
            ++tried;
            break;
        }
    }
    CHECK(tried >= 1);
}

namespace {

using AxisMaps = std::array<std::vector<std::int32_t>, 3>;

/// Collapses the hand-made T-mesh of `boxes` under the quantization of the per-axis coordinate maps,
/// with both checkers after every operator, dry (embedded = false) and then embedded, and checks the
/// end state: no zero left, `blocks_after` blocks, the hex count kept, valid. Returns the stats of both
/// runs, after checking they made the same operations (the embedding refused nothing).
std::array<collapse::CollapseStats, 2> collapse_hand_made(const std::vector<std::array<std::int32_t, 6>>& boxes,
                                                          const AxisMaps& maps, std::uint32_t zero_blocks,
                                                          std::uint32_t blocks_after) {
    std::array<collapse::CollapseStats, 2> out;
    for (const bool embedded : {false, true}) {
        CAPTURE(embedded);
        synth::TMeshOptions o;
        o.boxes = boxes;
        o.target_tets = 1500;
        auto g = synth::generate_tmesh(o);
        Complex& cx = g.model->cx;
        REQUIRE(cx.n_blocks() == boxes.size());
        synth::quantization_from_maps(g.info, cx, maps);
        REQUIRE(check_quantization(cx).empty());
        CHECK(zero_counts(cx).blocks == zero_blocks);
        const std::uint64_t hexes = hex_count(cx);
        collapse::CollapseOptions opt;
        opt.check = collapse::CheckMode::every;
        collapse::CollapseStats& st = out[embedded ? 1 : 0];
        const auto r = collapse::collapse_zeros(cx, embedded ? &g.model->mesh : nullptr, embedded ? &g.model->emb : nullptr,
                                                opt, st);
        MESSAGE("ops ", st.arc_collapses, "/", st.patch_collapses, "/", st.block_collapses, ", bisections ",
                st.patch_bisections, " + ", st.block_bisections, ", checks ", st.checks_run);
        REQUIRE_MESSAGE(r.ok, r.error);
        CHECK(zero_counts(cx).arcs == 0);
        CHECK(cx.n_blocks() == blocks_after);
        CHECK(hex_count(cx) == hexes);
        CHECK(check_tmesh(cx, {.after_collapse = true}).empty());
        if (embedded) CHECK(check_embedding(g.model->mesh, g.model->emb).empty());
    }
    const auto ops = [](const collapse::CollapseStats& st) {
        return std::tuple(st.arc_collapses, st.patch_collapses, st.block_collapses, st.patch_bisections, st.block_bisections);
    };
    CHECK(ops(out[0]) == ops(out[1]));
    return out;
}

}  // namespace

TEST_CASE("bisect/hand-made Fig. 13: a quasi-pillow patch with a T-node on each side is bisected twice, then collapses") {
    // a bottom layer (z in [0, 1]) of a middle block B2 = [1, 2] x [0, 3] between a left column split at
    // y = 1 and a right column split at y = 2, under one top block [0, 3] x [0, 3] x [1, 2]. With x in
    // [1, 2] of zero length B2 is a zero block, and its top face (the patch between B2 and the top block)
    // has, once its zero arcs collapse, two sides with one T-node each (at (1, 1, 1) from the left,
    // (2, 2, 1) from the right): a quasi-pillow patch that takes two bisections (Fig. 13 c, f) before it
    // is a pillow; B2's bottom face on the boundary likewise
    const auto st = collapse_hand_made({{0, 0, 0, 1, 1, 1}, {0, 1, 0, 1, 3, 1}, {1, 0, 0, 2, 3, 1},
                                        {2, 0, 0, 3, 2, 1}, {2, 2, 0, 3, 3, 1}, {0, 0, 1, 3, 3, 2}},
                                       {std::vector<std::int32_t>{0, 2, 2, 4}, {0, 1, 2, 3}, {0, 1, 2}}, 1, 5);
    CHECK(st[1].patch_bisections >= 4);  // measured: 6 patch and 2 block bisections
}

TEST_CASE("bisect/hand-made Fig. 14: a zero block with a T-arc on one side only is bisected, then collapses") {
    // a zero slab B = [0, 2] x [0, 1] x [1, 2] (z of zero length) on a bottom layer split at x = 1 and under
    // one top block: B's bottom side holds two patches (the T-arc at x = 1), its top side one; once B's
    // zero arcs collapse it is a quasi-pillow block, which takes the T-arc extended round it (Fig. 14 a-d)
    const auto st = collapse_hand_made({{0, 0, 0, 1, 1, 1}, {1, 0, 0, 2, 1, 1}, {0, 0, 1, 2, 1, 2}, {0, 0, 2, 2, 1, 3}},
                                       {std::vector<std::int32_t>{0, 2, 4}, {0, 2}, {0, 2, 2, 4}}, 1, 3);
    CHECK(st[1].block_bisections >= 1);  // measured: 1 block and 3 patch bisections
}

TEST_CASE("bisect/hand-made: a cycle of two zero arcs bounding no patch is bisected off its line block, then collapses") {
    // a corner column L = [0, 1] x [0, 2] x [0, 1] of zero extent along x and z (a line block along y), with
    // its +x neighbours split at y = 1 (R1, R2), its +z neighbours too (T1, T2), and one block D beyond: once
    // the zero arcs around L collapse, L's T-arcs at y = 1 on its +x and +z sides are two zero arcs between
    // the same two nodes, on no common patch. Their collapse would leave a zero loop; the block bisection
    // along them (Sec. 6.2) splits L at y = 1 with a pillow patch that collapses next. Without it (main
    // before it) the run stopped there: "arc .. also joins nodes .. (it would become a loop)".
    const auto st = collapse_hand_made({{0, 0, 0, 1, 2, 1}, {1, 0, 0, 2, 1, 1}, {1, 1, 0, 2, 2, 1},
                                        {0, 0, 1, 1, 1, 2}, {0, 1, 1, 1, 2, 2}, {1, 0, 1, 2, 2, 2}},
                                       {std::vector<std::int32_t>{0, 0, 2}, {0, 2, 4}, {0, 0, 2}}, 5, 1);
    CHECK(st[0].cycle_bisections == 1);  // measured: 15 arc, 19 pillow-patch, 6 block collapses, 2 + 1 bisections
    CHECK(st[1].cycle_bisections == 1);
}

TEST_CASE("bisect/block along a 2-cycle: refusals name why and change nothing") {
    // a conforming grid has no two arcs between the same nodes: every pair of arcs at a node is refused
    synth::TMeshOptions o;
    o.boxes = {{0, 0, 0, 1, 2, 1}, {1, 0, 0, 2, 1, 1}, {1, 1, 0, 2, 2, 1}, {0, 0, 1, 1, 1, 2}, {0, 1, 1, 1, 2, 2}, {1, 0, 1, 2, 2, 2}};
    o.target_tets = 800;
    auto g = synth::generate_tmesh(o);
    Complex& c = g.model->cx;
    synth::quantization_from_maps(g.info, c, {std::vector<std::int32_t>{0, 0, 2}, {0, 2, 4}, {0, 0, 2}});
    const auto before = std::make_tuple(c.arc_node, c.patch_arcs, c.block_patches);
    int tried = 0;
    for (std::uint32_t n = 0; n < c.n_nodes(); ++n) {
        const auto& hs = c.node_halfarcs[n];
        for (std::size_t i = 0; i + 1 < hs.size(); ++i) {
            const Arc a1 = hs[i].arc(), a2 = hs[i + 1].arc();
            const Block b = c.patch_block[c.arc_patches[a1.v].front().v][0];
            const std::string why = collapse::can_bisect_block_at_cycle(c, b, a1, a2);
            CHECK_MESSAGE(!why.empty(), a1.v, " ", a2.v);
            ShiftStats sst;
            DirtyVerts dirty;
            CHECK(collapse::bisect_block_at_cycle(c, nullptr, nullptr, b, a1, a2, sst, dirty) == why);
            ++tried;
        }
    }
    CHECK(tried > 10);
    CHECK(collapse::can_bisect_block_at_cycle(c, Block{0}, Arc{0}, Arc{0}) == "one arc, not a 2-cycle");
    CHECK(before == std::make_tuple(c.arc_node, c.patch_arcs, c.block_patches));
}
