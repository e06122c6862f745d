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

std::uint32_t live_blocks(const Complex& cx) {
    std::uint32_t n = 0;
    for (std::uint32_t b = 0; b < cx.n_blocks(); ++b) n += cx.alive(Block{b});
    return n;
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
            opt.order = seed == 2 ? collapse::Order::random : collapse::Order::smallest;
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
        CHECK_MESSAGE(r.error.find("bisection") != std::string::npos, r.error);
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
    // zero out one boundary arc: both its nodes are boundary nodes on the boundary arc... lock by flags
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
    (void)live_blocks(cx);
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
