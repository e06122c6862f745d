// engine/collapse: the connectivity updates of Sec. 4.1 and the strategy of Sec. 6.2, on generated T-meshes.
#include <doctest/doctest.h>

#include <tuple>

#include "check/check_tmesh.hpp"
#include "collapse/collapse.hpp"
#include "core/str.hpp"
#include "quantize/check_quantization.hpp"
#include "synth/tmesh_gen.hpp"

using namespace hexc;

namespace {

synth::GeneratedTMesh conforming(synth::Domain d, std::uint32_t blocks, std::uint64_t seed, bool features = false) {
    synth::TMeshOptions o;
    o.domain = d;
    o.blocks = blocks;
    o.target_tets = 800;
    o.seed = seed;
    o.conforming = true;
    o.features = features;
    return synth::generate_tmesh(o);
}

std::string rules(const std::vector<Violation>& v) {
    std::string s;
    for (const auto& x : v) s += x.rule + ": " + x.detail + "\n";
    return s;
}

}  // namespace

TEST_CASE("collapse/conforming generator: a grid of blocks, no T-junctions") {
    for (const synth::Domain d : {synth::Domain::box, synth::Domain::L, synth::Domain::frame}) {
        CAPTURE(synth::to_string(d));
        const auto g = conforming(d, 27, 3);
        const Complex& cx = g.model->cx;
        CHECK(check_tmesh(cx).empty());
        for (std::uint32_t p = 0; p < cx.n_patches(); ++p) CHECK(cx.patch_arcs[p].size() == 4);
        CHECK(cx.n_blocks() >= 8);
    }
}

TEST_CASE("collapse/connectivity alone (dry run): every zero of a conforming grid collapses, the T-mesh valid after each") {
    for (const synth::Domain d : {synth::Domain::box, synth::Domain::L, synth::Domain::U, synth::Domain::frame})
        for (const std::uint64_t seed : {1u, 2u, 3u}) {
            CAPTURE(synth::to_string(d));
            CAPTURE(seed);
            auto g = conforming(d, 64, seed);
            Complex& cx = g.model->cx;
            synth::random_quantization(g.info, cx, seed, 0.4);
            REQUIRE(check_quantization(cx).empty());
            const ZeroCounts z0 = zero_counts(cx);
            CHECK(z0.arcs > 0);
            const std::uint64_t hexes = hex_count(cx);
            const std::uint32_t blocks0 = cx.n_blocks();
            collapse::CollapseOptions opt;
            opt.check = collapse::CheckMode::every;
            opt.order = seed == 2 ? collapse::Order::random : seed == 3 ? collapse::Order::coordinated : collapse::Order::smallest;
            collapse::CollapseStats st;
            const collapse::CollapseResult r = collapse::collapse_zeros(cx, nullptr, nullptr, opt, st);
            REQUIRE_MESSAGE(r.ok, r.error);
            CHECK(st.arc_collapses >= 1);
            CHECK(st.block_collapses == z0.blocks);  // a conforming grid: each zero block is a pillow in the end
            CHECK(blocks0 - cx.n_blocks() == z0.blocks);
            CHECK(st.checks_run == st.arc_collapses + st.patch_collapses + st.block_collapses + 2);
            const auto v = check_tmesh(cx, {.after_collapse = true});
            CHECK_MESSAGE(v.empty(), rules(v));
            CHECK(hex_count(cx) == hexes);  // collapsing removes only cells of zero volume
            const ZeroCounts z = zero_counts(cx);
            CHECK(z.arcs + z.patches + z.blocks == 0);
        }
}

TEST_CASE("collapse/dry runs are deterministic") {
    auto run = [](collapse::Order o) {
        auto g = conforming(synth::Domain::box, 64, 5);
        Complex& cx = g.model->cx;
        synth::random_quantization(g.info, cx, 5, 0.5);
        collapse::CollapseOptions opt;
        opt.order = o;
        opt.seed = 9;
        collapse::CollapseStats st;
        const auto r = collapse::collapse_zeros(cx, nullptr, nullptr, opt, st);
        return std::make_tuple(r.ok, r.error, cx.arc_node, cx.patch_arcs);
    };
    // NB: the random order can corner a zero block between two boundary patches (a block flat in two axes
    // along a domain crease); like the reference it then stops with that block named. Same seed, same
    // outcome either way.
    CHECK(run(collapse::Order::random) == run(collapse::Order::random));
    const auto s = run(collapse::Order::smallest);
    CHECK(std::get<0>(s));
    CHECK(s == run(collapse::Order::smallest));
    const auto c = run(collapse::Order::coordinated);
    CHECK_MESSAGE(std::get<0>(c), std::get<1>(c));
    CHECK(c == run(collapse::Order::coordinated));
}

TEST_CASE("collapse/T-meshes (dry run): valid after every operator, and a quasi-pillow element is named when bisection is needed") {
    int finished = 0, need_bisection = 0;
    for (const std::uint64_t seed : {1u, 2u, 3u, 4u, 5u, 6u}) {
        CAPTURE(seed);
        synth::TMeshOptions o;
        o.blocks = 16;
        o.target_tets = 800;
        o.seed = seed;
        auto g = synth::generate_tmesh(o);
        Complex& cx = g.model->cx;
        synth::random_quantization(g.info, cx, seed, 0.3);
        collapse::CollapseOptions opt;
        opt.check = collapse::CheckMode::every;
        collapse::CollapseStats st;
        const collapse::CollapseResult r = collapse::collapse_zeros(cx, nullptr, nullptr, opt, st);
        if (r.ok) {
            ++finished;
            CHECK(check_tmesh(cx, {.after_collapse = true}).empty());
            continue;
        }
        // never an invariant violation: only the named missing operator
        CHECK_MESSAGE(r.error.find("check_") == std::string::npos, r.error);
        CHECK_MESSAGE((r.error.find("bisect") != std::string::npos || r.error.find("cannot collapse") != std::string::npos), r.error);
        ++need_bisection;
    }
    CHECK(finished + need_bisection == 6);
}

TEST_CASE("collapse/connectivity: an arc collapse moves every arc end and shrinks the patch side") {
    auto g = conforming(synth::Domain::box, 8, 1);
    Complex& cx = g.model->cx;
    synth::random_quantization(g.info, cx, 1, 0.0);
    // any interior arc: collapse its first halfarc
    Arc a;
    for (std::uint32_t i = 0; i < cx.n_arcs() && !a.valid(); ++i)
        if (!(cx.arc_flags[i] & flag_boundary)) a = Arc{i};
    REQUIRE(a.valid());
    const Node from = cx.arc_node[a.v][0], to = cx.arc_node[a.v][1];
    const std::size_t val = cx.node_halfarcs[from.v].size() + cx.node_halfarcs[to.v].size();
    const std::vector<Patch> patches = cx.arc_patches[a.v];
    std::vector<std::size_t> sizes;
    for (const Patch p : patches) sizes.push_back(cx.patch_arcs[p.v].size());
    REQUIRE(collapse::can_collapse_arc(cx, HalfArc(a, false)).empty());
    collapse::collapse_arc_connectivity(cx, HalfArc(a, false));
    CHECK_FALSE(cx.alive(a));
    CHECK_FALSE(cx.alive(from));
    CHECK(cx.node_halfarcs[to.v].size() == val - 2);
    for (std::size_t i = 0; i < patches.size(); ++i) CHECK(cx.patch_arcs[patches[i].v].size() == sizes[i] - 1);
    const auto v = check_tmesh(cx, {.degenerate = true});
    CHECK_MESSAGE(v.empty(), rules(v));
    // a non-degenerate check sees the empty patch sides
    CHECK_FALSE(check_tmesh(cx).empty());
    CHECK_FALSE(collapse::can_collapse_arc(cx, HalfArc(a, false)).empty());
}

TEST_CASE("collapse/an invalid quantization is stopped with the element named") {
    auto g = conforming(synth::Domain::box, 27, 2);
    Complex& cx = g.model->cx;
    synth::random_quantization(g.info, cx, 2, 0.0);
    // one boundary arc set to 0 alone: the opposite sides of its patches no longer agree, and no collapse
    // can remove it (its parallel arcs keep their lengths)
    Arc a;
    for (std::uint32_t i = 0; i < cx.n_arcs() && !a.valid(); ++i)
        if (cx.arc_flags[i] & flag_boundary) a = Arc{i};
    REQUIRE(a.valid());
    cx.arc_length[a.v] = 0;
    collapse::CollapseOptions opt;
    opt.check = collapse::CheckMode::off;
    collapse::CollapseStats st;
    const auto r = collapse::collapse_zeros(cx, nullptr, nullptr, opt, st);
    CHECK_FALSE(r.ok);
    CHECK_MESSAGE(r.error.find("zero") != std::string::npos, r.error);
    CHECK(st.arc_collapses + st.patch_collapses + st.block_collapses < 3);
}

TEST_CASE("collapse/embedded: zero arcs, pillow patches and blocks of conforming grids collapse with the embedding valid after each") {
    for (const synth::Domain d : {synth::Domain::box, synth::Domain::L})
        for (const std::uint64_t seed : {1u, 2u}) {
            CAPTURE(synth::to_string(d));
            CAPTURE(seed);
            auto g = conforming(d, 27, seed);
            Model& md = *g.model;
            synth::random_quantization(g.info, md.cx, seed, 0.4);
            REQUIRE(check_quantization(md.cx).empty());
            collapse::CollapseOptions opt;
            opt.check = collapse::CheckMode::every;
            collapse::CollapseStats st;
            const auto r = collapse::collapse_zeros(md.cx, &md.mesh, &md.emb, opt, st);
            MESSAGE("arc collapses ", st.arc_collapses, ", patch ", st.patch_collapses, ", block ", st.block_collapses,
                    ", splits ", st.shift.edge_splits + st.shift.face_splits + st.shift.tet_splits, ": ", r.error);
            CHECK(st.arc_collapses >= 1);
            CHECK_MESSAGE(r.error.find("check_") == std::string::npos, r.error);
        }
}

namespace {

/// A conforming 3x3x3 grid of the unit box (2 cuts per axis) with per-axis integer maps of its 4
/// coordinates. Post: the quantization is valid.
synth::GeneratedTMesh grid333(const std::array<std::vector<std::int32_t>, 3>& map, bool features = false) {
    auto g = conforming(synth::Domain::box, 27, 7, features);
    for (int k = 0; k < 3; ++k) REQUIRE(g.info.coords[k].size() == 4);
    synth::quantization_from_maps(g.info, g.model->cx, map);
    REQUIRE(check_quantization(g.model->cx).empty());
    return g;
}

struct Run {
    collapse::CollapseResult r;
    collapse::CollapseStats st;
};

Run collapse_grid(synth::GeneratedTMesh& g, bool embedded) {
    Model& md = *g.model;
    collapse::CollapseOptions opt;
    opt.check = collapse::CheckMode::every;
    Run run;
    run.r = collapse::collapse_zeros(md.cx, embedded ? &md.mesh : nullptr, embedded ? &md.emb : nullptr, opt, run.st);
    return run;
}

}  // namespace

TEST_CASE("collapse/hand-made: a zero slab between two slabs, and one on the boundary") {
    for (const bool on_boundary : {false, true}) {
        CAPTURE(on_boundary);
        const std::vector<std::int32_t> x = on_boundary ? std::vector<std::int32_t>{0, 0, 1, 2} : std::vector<std::int32_t>{0, 1, 1, 2};
        using V = std::vector<std::int32_t>;
        auto g = grid333({x, V{0, 1, 2, 3}, V{0, 1, 2, 3}});
        const Run run = collapse_grid(g, false);
        REQUIRE_MESSAGE(run.r.ok, run.r.error);
        const Complex& cx = g.model->cx;
        CHECK(cx.n_blocks() == 18);
        CHECK(run.st.block_collapses == 9);
        CHECK(run.st.arc_collapses == 16);  // the slab's 4x4 zero arcs along U
        // the boundary stays where it was: every boundary patch of the result is still on the boundary
        CHECK(check_tmesh(cx, {.after_collapse = true}).empty());
    }
}

TEST_CASE("collapse/hand-made: a zero column (two zero axes) collapses through pillow patches of two zero arcs") {
    using V = std::vector<std::int32_t>;
    auto g = grid333({V{0, 1, 1, 2}, V{0, 1, 1, 2}, V{0, 1, 2, 3}});
    const Run run = collapse_grid(g, false);
    REQUIRE_MESSAGE(run.r.ok, run.r.error);
    // 27 blocks, the middle slab in U (9) and in V (9) share the column (3): 15 collapse
    CHECK(g.model->cx.n_blocks() == 12);
    CHECK(run.st.block_collapses == 15);
    CHECK(zero_counts(g.model->cx).arcs == 0);
}

TEST_CASE("collapse/hand-made: zero slabs next to a feature surface collapse with the feature stationary") {
    // the generator's conforming grid with features marks one or two of the interior cut planes (and
    // flags the planes of its feature curves); take the first seed with an unflagged plane next to one
    for (std::uint64_t seed = 1; seed <= 40; ++seed) {
        auto g = conforming(synth::Domain::box, 27, seed, true);
        const synth::TMeshInfo& info = g.info;
        std::array<std::vector<std::int32_t>, 3> map;
        int zero_steps = 0;
        for (int k = 0; k < 3; ++k) {
            if (info.coords[k].size() != 4) break;
            map[k] = {0, 1, 2, 3};
            // one zero step between an unflagged interior plane and a feature plane next to it
            for (std::size_t i = 1; i + 1 < 4; ++i) {
                if (info.coord_flags[k][i]) continue;
                const bool below = info.coord_flags[k][i - 1] & flag_feature, above = info.coord_flags[k][i + 1] & flag_feature;
                if (!below && !above) continue;
                for (std::size_t j = below ? i : i + 1; j < 4; ++j) map[k][j] -= 1;
                ++zero_steps;
                break;
            }
        }
        if (zero_steps == 0 || map[2].size() != 4) continue;
        CAPTURE(seed);
        synth::quantization_from_maps(info, g.model->cx, map);
        REQUIRE(check_quantization(g.model->cx).empty());
        REQUIRE(zero_counts(g.model->cx).arcs > 0);
        const Run run = collapse_grid(g, false);
        CHECK_MESSAGE(run.r.ok, run.r.error);
        CHECK(run.st.block_collapses >= 1);
        return;
    }
    FAIL("no seed in 1..40 gives a feature plane with an unflagged neighbour");
}

TEST_CASE("collapse/T-meshes with bisection (dry run): quasi-pillow patches are bisected by the strategy, every operator checked") {
    std::uint64_t bisections = 0;
    int finished = 0, runs = 0;
    for (const synth::Domain d : {synth::Domain::box, synth::Domain::L})
        for (const std::uint32_t blocks : {8u, 12u, 16u})
            for (const std::uint64_t seed : {1u, 2u, 3u, 4u, 5u, 6u}) {
                CAPTURE(blocks);
                CAPTURE(seed);
                synth::TMeshOptions o;
                o.domain = d;
                o.blocks = blocks;
                o.target_tets = 800;
                o.seed = seed;
                auto g = synth::generate_tmesh(o);
                Complex& cx = g.model->cx;
                synth::random_quantization(g.info, cx, seed, 0.3);
                const std::uint64_t hexes = hex_count(cx);
                collapse::CollapseOptions opt;
                opt.check = collapse::CheckMode::every;
                collapse::CollapseStats st;
                const auto r = collapse::collapse_zeros(cx, nullptr, nullptr, opt, st);
                ++runs;
                bisections += st.patch_bisections;
                CHECK_MESSAGE(r.error.find("check_") == std::string::npos, r.error);
                if (!r.ok) continue;
                ++finished;
                CHECK(hex_count(cx) == hexes);
            }
    MESSAGE("runs ", runs, ", finished ", finished, ", patch bisections ", bisections);
    CHECK(bisections >= 20);
    CHECK(finished >= runs / 4);
}

TEST_CASE("collapse/dry run: a pillow patch that is the last link between two parts of the domain waits") {
    // fuzz_collapse --seed 2 --dry-run cases 12 and 34: the random order once collapsed an interior pillow
    // patch whose two blocks nothing else joined (op 90 and op 52), leaving zero blocks bounded by two
    // boundary patches with the same two arcs, which no operator removes (it stopped at "arc .. also joins
    // nodes .. (it would become a loop)"); refused, the patch waits and both runs finish
    struct Fuzzed {
        synth::Domain d;
        std::uint32_t blocks, tets, seed;
        int zeros_percent;  // of the driver's 0.2 + 0.4 k / 100
        std::uint32_t qseed, oseed;
    };
    for (const Fuzzed& f : {Fuzzed{synth::Domain::box, 26, 2819, 2142465271u, 77, 2779871289u, 2569769350u},
                            Fuzzed{synth::Domain::U, 19, 1548, 2641843916u, 50, 280697485u, 2402784542u}}) {
        CAPTURE(f.seed);
        synth::TMeshOptions o;
        o.domain = f.d;
        o.blocks = f.blocks;
        o.target_tets = f.tets;
        o.seed = f.seed;
        o.conforming = true;
        auto g = synth::generate_tmesh(o);
        Complex& cx = g.model->cx;
        synth::random_quantization(g.info, cx, f.qseed, 0.2 + 0.4 * f.zeros_percent / 100.0);
        REQUIRE(check_quantization(cx).empty());
        const std::uint64_t hexes = hex_count(cx);
        collapse::CollapseOptions opt;
        opt.check = collapse::CheckMode::every;
        opt.order = collapse::Order::random;
        opt.seed = f.oseed;
        collapse::CollapseStats st;
        const auto r = collapse::collapse_zeros(cx, nullptr, nullptr, opt, st);
        REQUIRE_MESSAGE(r.ok, r.error);
        CHECK(hex_count(cx) == hexes);
        CHECK(check_tmesh(cx, {.after_collapse = true}).empty());
    }
}
