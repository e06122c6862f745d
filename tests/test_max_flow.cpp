// MaxFlow (engine/core/max_flow.hpp): the flow equals the minimum cut, found by brute force over every
// s-t partition on small random graphs, and the reported source side is a minimum cut.
#include <doctest/doctest.h>

#include <random>

#include "core/max_flow.hpp"

using hexc::MaxFlow;

namespace {

struct Arc {
    std::uint32_t a, b;
    std::int64_t ab, ba;
};

std::int64_t cut_value(const std::vector<Arc>& arcs, std::uint32_t side_mask) {
    std::int64_t c = 0;
    for (const Arc& x : arcs) {
        const bool sa = (side_mask >> x.a) & 1, sb = (side_mask >> x.b) & 1;
        if (sa && !sb) c += x.ab;
        if (sb && !sa) c += x.ba;
    }
    return c;
}

}  // namespace

TEST_CASE("max_flow: equals the brute-force minimum cut on 300 random graphs, and source_side is one") {
    std::mt19937 rng(7);
    for (int round = 0; round < 300; ++round) {
        const std::uint32_t n = 2 + rng() % 9;  // 2..10 nodes, s = 0, t = n - 1
        std::vector<Arc> arcs;
        const int m = static_cast<int>(rng() % (3 * n));
        for (int k = 0; k < m; ++k) {
            const std::uint32_t a = rng() % n, b = rng() % n;
            if (a == b) continue;
            arcs.push_back({a, b, static_cast<std::int64_t>(rng() % 20), static_cast<std::int64_t>(rng() % 3 == 0 ? rng() % 20 : 0)});
        }
        MaxFlow mf(n);
        for (const Arc& x : arcs) mf.add_edge(x.a, x.b, x.ab, x.ba);
        const std::int64_t flow = mf.run(0, n - 1);
        std::int64_t best = -1;
        for (std::uint32_t mask = 0; mask < (1u << n); ++mask) {
            if (!(mask & 1) || (mask >> (n - 1)) & 1) continue;  // s on the source side, t not
            const std::int64_t c = cut_value(arcs, mask);
            if (best < 0 || c < best) best = c;
        }
        CAPTURE(round);
        CHECK(flow == best);
        std::uint32_t side = 0;
        for (std::uint32_t v = 0; v < n; ++v) side |= std::uint32_t{mf.source_side(v)} << v;
        CHECK(mf.source_side(0));
        CHECK_FALSE(mf.source_side(n - 1));
        CHECK(cut_value(arcs, side) == flow);
    }
}

TEST_CASE("max_flow: a long chain (no recursion limit) and a grid whose minimum cut is its narrow waist") {
    // chain of 200000 nodes: the flow is the smallest capacity on it
    const std::uint32_t n = 200000;
    MaxFlow chain(n);
    for (std::uint32_t v = 0; v + 1 < n; ++v) chain.add_edge(v, v + 1, v == 123456 ? 3 : 10, 0);
    CHECK(chain.run(0, n - 1) == 3);
    CHECK(chain.source_side(123456));
    CHECK_FALSE(chain.source_side(123457));
    // 20 x 20 grid, unit capacities both ways, s joined to column 0, t to column 19 (by large arcs):
    // the cut is one column of 20 horizontal arcs
    const std::uint32_t w = 20, s = w * w, t = w * w + 1;
    MaxFlow grid(w * w + 2);
    for (std::uint32_t y = 0; y < w; ++y)
        for (std::uint32_t x = 0; x < w; ++x) {
            const std::uint32_t v = y * w + x;
            if (x + 1 < w) grid.add_edge(v, v + 1, 1, 1);
            if (y + 1 < w) grid.add_edge(v, v + w, 1, 1);
        }
    for (std::uint32_t y = 0; y < w; ++y) {
        grid.add_edge(s, y * w, 1000, 0);
        grid.add_edge(y * w + w - 1, t, 1000, 0);
    }
    CHECK(grid.run(s, t) == 20);
    CHECK(grid.source_side(0));
    CHECK_FALSE(grid.source_side(1));  // the smallest source side: column 0 only
}
