#include "build/split_blocks.hpp"

#include <algorithm>
#include <optional>
#include <stdexcept>
#include <utility>

#include "core/local.hpp"
#include "core/str.hpp"
#include "param/charts.hpp"

namespace hexc {

namespace {

/// floor(x / L) * L subtracted: x reduced into [0, L). Pre: L > 0.
mpq_class reduce(const mpq_class& x, const mpq_class& L) {
    const mpq_class q = x / L;
    mpz_class f;
    mpz_fdiv_q(f.get_mpz_t(), q.get_num_mpz_t(), q.get_den_mpz_t());
    mpq_class out = x - mpq_class(f) * L;
    out.canonicalize();
    return out;
}

using EdgeKey = std::pair<std::uint32_t, std::uint32_t>;

/// One edge of a block tet with the axis values of its ends (low vertex id first) in that tet's chart.
struct BlockEdge {
    EdgeKey key;
    mpq_class x0, x1;
};

/// Every edge of the block's tets once (the first tet containing it, by tet index), sorted by key.
std::vector<BlockEdge> block_edges(const SeamlessArrays& a, int axis) {
    std::vector<BlockEdge> out;
    for (std::size_t t = 0; t < a.tets.size(); ++t) {
        if (!a.in_block[t]) continue;
        for (const auto& ev : local::edge_vert) {
            int i = ev[0], j = ev[1];
            if (a.tets[t][i] > a.tets[t][j]) std::swap(i, j);
            out.push_back({{a.tets[t][i], a.tets[t][j]}, a.uvw[4 * t + i][axis], a.uvw[4 * t + j][axis]});
        }
    }
    std::stable_sort(out.begin(), out.end(), [](const BlockEdge& x, const BlockEdge& y) { return x.key < y.key; });
    out.erase(std::unique(out.begin(), out.end(), [](const BlockEdge& x, const BlockEdge& y) { return x.key == y.key; }),
              out.end());
    return out;
}

/// The plane value c + kL strictly between x0 and x1, if any (k = 0 only when L == 0). Throws when
/// two planes fall in between (an edge longer than a period).
std::optional<mpq_class> crossing_plane(const mpq_class& x0, const mpq_class& x1, const mpq_class& c, const mpq_class& L,
                                        const EdgeKey& key) {
    const mpq_class lo = std::min(x0, x1), hi = std::max(x0, x1);
    mpq_class s = c;
    if (L > 0) s = lo + (reduce(c - lo, L));  // the first plane at or above lo
    if (s == lo && L > 0) s += L;
    if (!(s > lo && s < hi)) return std::nullopt;
    if (L > 0 && s + L < hi)
        throw std::runtime_error(str("edge (", key.first, ' ', key.second, ") spans a whole period ", L, " of the block axis"));
    return s;
}

/// Simplices of one kind (tets, triangles, edges) with per-vertex incidence, split edge by edge.
template <std::size_t N>
struct Simplices {
    std::vector<std::array<std::uint32_t, N>>& s;
    std::vector<std::vector<std::uint32_t>> inc;

    Simplices(std::vector<std::array<std::uint32_t, N>>& items, std::size_t n_verts) : s(items), inc(n_verts) {
        for (std::uint32_t i = 0; i < s.size(); ++i)
            for (const std::uint32_t v : s[i]) inc[v].push_back(i);
    }

    /// Replaces every simplex containing a and b by its two halves: the one with b -> n keeps the index,
    /// the one with a -> n is appended; on_split(old index, new index, local a, local b) runs for each.
    /// Pre: n == inc.size() (the new vertex).
    template <class F>
    void split(std::uint32_t a, std::uint32_t b, std::uint32_t n, F&& on_split) {
        inc.emplace_back();
        std::vector<std::uint32_t> both;
        for (const std::uint32_t i : inc[a])
            if (std::find(s[i].begin(), s[i].end(), b) != s[i].end()) both.push_back(i);
        for (const std::uint32_t i : both) {
            const auto la = static_cast<int>(std::find(s[i].begin(), s[i].end(), a) - s[i].begin());
            const auto lb = static_cast<int>(std::find(s[i].begin(), s[i].end(), b) - s[i].begin());
            const auto j = static_cast<std::uint32_t>(s.size());
            s.push_back(s[i]);
            s[i][lb] = n;
            s[j][la] = n;
            std::replace(inc[b].begin(), inc[b].end(), i, j);
            for (int k = 0; k < static_cast<int>(N); ++k)
                if (k != la && k != lb) inc[s[i][k]].push_back(j);
            inc[n].push_back(i);
            inc[n].push_back(j);
            on_split(i, j, la, lb);
        }
    }
};

void no_payload(std::uint32_t, std::uint32_t, int, int) {}

}  // namespace

mpq_class choose_iso_value(const SeamlessArrays& a, const SplitPlan& plan) {
    const bool periodic = plan.period > 0;
    const mpq_class& L = plan.period;
    std::vector<mpq_class> cand;
    for (std::size_t t = 0; t < a.tets.size(); ++t)
        if (a.in_block[t])
            for (int i = 0; i < 4; ++i) {
                const mpq_class& x = a.uvw[4 * t + i][plan.axis];
                if (periodic) cand.push_back(reduce(x, L));
                else if (x > plan.lo && x < plan.hi) cand.push_back(x);
            }
    std::sort(cand.begin(), cand.end());
    cand.erase(std::unique(cand.begin(), cand.end()), cand.end());
    const mpq_class mid = (plan.lo + plan.hi) / 2;
    if (cand.empty()) return mid;
    // count[i] = edges whose open interval contains cand[i]: a difference array over candidate ranges
    std::vector<std::int64_t> diff(cand.size() + 1, 0);
    auto add_open = [&](const mpq_class& lo, const mpq_class& hi) {  // candidates strictly inside (lo, hi)
        const auto b = std::upper_bound(cand.begin(), cand.end(), lo) - cand.begin();
        const auto e = std::lower_bound(cand.begin(), cand.end(), hi) - cand.begin();
        if (b < e) ++diff[static_cast<std::size_t>(b)], --diff[static_cast<std::size_t>(e)];
    };
    for (const BlockEdge& e : block_edges(a, plan.axis)) {
        const mpq_class lo = std::min(e.x0, e.x1), hi = std::max(e.x0, e.x1);
        if (lo == hi) continue;
        if (!periodic) {
            add_open(lo, hi);
            continue;
        }
        if (hi - lo >= L)
            throw std::runtime_error(str("edge (", e.key.first, ' ', e.key.second, ") spans a whole period ", L, " of the block axis"));
        const mpq_class p = reduce(lo, L), q = p + (hi - lo);
        add_open(p, q);
        if (q > L) {  // wraps: (L, q) is [0, q - L) on the circle, 0 included
            add_open(-1, q - L);
        }
    }
    std::size_t best = 0;
    std::int64_t run = 0, best_count = -1;
    for (std::size_t i = 0; i < cand.size(); ++i) {
        run += diff[i];
        const bool better = best_count < 0 || run < best_count ||
                            (run == best_count && !periodic && abs(cand[i] - mid) < abs(cand[best] - mid));
        if (better) best = i, best_count = run;
    }
    return cand[best];
}

SplitResult split_at_iso_value(SeamlessArrays& a, const SplitPlan& plan, const mpq_class& c) {
    const mpq_class L = plan.period > 0 ? plan.period : mpq_class(0);
    SplitResult res;
    res.iso = L > 0 ? reduce(c, L) : c;
    // the crossed edges and their parameters, measured from the lower vertex id
    std::vector<std::pair<EdgeKey, mpq_class>> cuts;
    for (std::size_t t = 0; t < a.tets.size(); ++t) {
        if (!a.in_block[t]) continue;
        for (const auto& ev : local::edge_vert) {
            int i = ev[0], j = ev[1];
            if (a.tets[t][i] > a.tets[t][j]) std::swap(i, j);
            const EdgeKey key{a.tets[t][i], a.tets[t][j]};
            const mpq_class &x0 = a.uvw[4 * t + i][plan.axis], &x1 = a.uvw[4 * t + j][plan.axis];
            const auto s = crossing_plane(x0, x1, res.iso, L, key);
            if (!s) continue;
            mpq_class lambda = (*s - x0) / (x1 - x0);
            lambda.canonicalize();
            cuts.emplace_back(key, lambda);
        }
    }
    std::stable_sort(cuts.begin(), cuts.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
    for (std::size_t i = 1; i < cuts.size(); ++i)
        if (cuts[i].first == cuts[i - 1].first && cuts[i].second != cuts[i - 1].second)
            throw std::runtime_error(str("edge (", cuts[i].first.first, ' ', cuts[i].first.second,
                                         "): the block charts of its tets disagree where the iso-surface crosses it"));
    cuts.erase(std::unique(cuts.begin(), cuts.end(), [](const auto& x, const auto& y) { return x.first == y.first; }), cuts.end());

    const std::size_t nv = a.pos.size();
    Simplices<4> tets(a.tets, nv);
    Simplices<3> walls(a.walls, nv), ffaces(a.feature_faces, nv);
    Simplices<2> fedges(a.feature_edges, nv);
    for (const auto& [key, lambda] : cuts) {
        const auto [u, v] = key;
        const auto n = static_cast<std::uint32_t>(a.pos.size());
        const double ld = round_to_double(lambda);
        a.pos.push_back(a.pos[u] + ld * (a.pos[v] - a.pos[u]));
        const auto& t = lambda;  // clang < 16 cannot capture a structured binding
        tets.split(u, v, n, [&](std::uint32_t i, std::uint32_t j, int lu, int lv) {
            // the new corner in tet i's own chart: the same affine point in every chart
            Vec3Q x;
            for (int k = 0; k < 3; ++k) {
                x[k] = a.uvw[4 * i + lu][k] + t * (a.uvw[4 * i + lv][k] - a.uvw[4 * i + lu][k]);
                x[k].canonicalize();
            }
            for (int k = 0; k < 4; ++k) a.uvw.push_back(a.uvw[4 * i + k]);
            a.uvw[4 * i + lv] = x;
            a.uvw[4 * j + lu] = x;
            a.in_block.push_back(a.in_block[i]);
        });
        walls.split(u, v, n, no_payload);
        ffaces.split(u, v, n, no_payload);
        fedges.split(u, v, n, no_payload);
        ++res.edges_split;
    }
    // the block's faces in a plane become walls (each face once, by its sorted vertex triple)
    std::vector<std::array<std::uint32_t, 3>> added;
    for (std::size_t t = 0; t < a.tets.size(); ++t) {
        if (!a.in_block[t]) continue;
        for (const auto& f : local::face_vert) {
            const mpq_class& x = a.uvw[4 * t + f[0]][plan.axis];
            if (x != a.uvw[4 * t + f[1]][plan.axis] || x != a.uvw[4 * t + f[2]][plan.axis]) continue;
            if ((L > 0 ? reduce(x, L) : x) != res.iso) continue;
            std::array<std::uint32_t, 3> tri{a.tets[t][f[0]], a.tets[t][f[1]], a.tets[t][f[2]]};
            std::sort(tri.begin(), tri.end());
            added.push_back(tri);
        }
    }
    std::sort(added.begin(), added.end());
    added.erase(std::unique(added.begin(), added.end()), added.end());
    res.walls_added = static_cast<std::uint32_t>(added.size());
    a.walls.insert(a.walls.end(), added.begin(), added.end());
    return res;
}

}  // namespace hexc
