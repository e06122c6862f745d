#include "quantize/separation.hpp"

#include <algorithm>
#include <map>
#include <numeric>
#include <set>
#include <tuple>

#include "core/str.hpp"

namespace hexc {

namespace {

struct UnionFind {
    std::vector<std::uint64_t> up;
    explicit UnionFind(std::uint64_t n) : up(n) { std::iota(up.begin(), up.end(), 0); }
    std::uint64_t root(std::uint64_t x) {
        while (up[x] != x) x = up[x] = up[up[x]];
        return x;
    }
    void join(std::uint64_t a, std::uint64_t b) {
        a = root(a), b = root(b);
        if (a != b) up[std::max(a, b)] = std::min(a, b);  // smallest id is the root: deterministic
    }
};

/// The integer points of all patches, numbered patch by patch, (i, j) row-major.
struct PointIndex {
    std::vector<std::uint64_t> base;  ///< per patch, plus the total at the end
    std::vector<std::int64_t> w, h;   ///< per patch: side 0 and side 1 sums

    explicit PointIndex(const Complex& cx) {
        base.push_back(0);
        for (std::uint32_t p = 0; p < cx.n_patches(); ++p) {
            w.push_back(cx.patch_side_length(Patch{p}, 0));
            h.push_back(cx.patch_side_length(Patch{p}, 1));
            base.push_back(base.back() + static_cast<std::uint64_t>((w.back() + 1) * (h.back() + 1)));
        }
    }
    [[nodiscard]] std::uint64_t total() const { return base.back(); }
    [[nodiscard]] std::uint64_t id(const PatchPoint& q) const {
        return base[q.p.v] + static_cast<std::uint64_t>(q.i * (h[q.p.v] + 1) + q.j);
    }
    [[nodiscard]] PatchPoint point(std::uint64_t id) const {
        const auto it = std::upper_bound(base.begin(), base.end(), id) - 1;
        const std::uint32_t p = static_cast<std::uint32_t>(it - base.begin());
        const auto off = static_cast<std::int64_t>(id - *it);
        return {Patch{p}, off / (h[p] + 1), off % (h[p] + 1)};
    }
};

/// Where the integer points of patch p lie in block b's frame: origin + i e0 + j e1.
struct PatchPlacement {
    IVec3 origin, e0, e1;
    [[nodiscard]] IVec3 at(std::int64_t i, std::int64_t j) const {
        return {origin[0] + i * e0[0] + j * e1[0], origin[1] + i * e0[1] + j * e1[1], origin[2] + i * e0[2] + j * e1[2]};
    }
};

PatchPlacement placement(const Complex& cx, const BlockNodes& bn, Patch p, Block b) {
    const Node start = cx.halfarc_from(cx.patch_arcs[p.v][cx.patch_side_begin[p.v][0]]);
    return {bn.at(start), unit(side_dir_in(cx, p, 0, b)), unit(side_dir_in(cx, p, 1, b))};
}

/// A union edge: points a and b have equal coordinates in block `block`.
struct Link {
    std::uint64_t a, b;
    Block block;
};

/// Joins every pair of points with equal coordinates in each block; returns the joins made (a path per
/// coordinate). Sets `invalid` when a block's geometry is inconsistent.
std::vector<Link> join_points(const Complex& cx, const PointIndex& ix, UnionFind& uf, std::string& invalid) {
    std::vector<Link> links;
    std::vector<std::pair<IVec3, std::uint64_t>> pts;
    for (std::uint32_t b = 0; b < cx.n_blocks(); ++b) {
        const BlockNodes bn = block_nodes(cx, Block{b});
        if (!bn.inconsistency.empty()) {
            invalid = bn.inconsistency;
            return links;
        }
        pts.clear();
        for (const HalfPatch hp : cx.block_patches[b]) {
            const Patch p = hp.patch();
            const PatchPlacement pl = placement(cx, bn, p, Block{b});
            for (std::int64_t i = 0; i <= ix.w[p.v]; ++i)
                for (std::int64_t j = 0; j <= ix.h[p.v]; ++j) pts.emplace_back(pl.at(i, j), ix.id({p, i, j}));
        }
        std::sort(pts.begin(), pts.end());
        for (std::size_t k = 1; k < pts.size(); ++k)
            if (pts[k].first == pts[k - 1].first) {
                uf.join(pts[k].second, pts[k - 1].second);
                links.push_back({pts[k - 1].second, pts[k].second, Block{b}});
            }
    }
    return links;
}

/// The entities a carrier's closure belongs to.
const std::vector<std::uint32_t>& entities_of(const CriticalEntities& ce, const CellRef& c) {
    return c.dim == 0 ? ce.node_in[c.id] : c.dim == 1 ? ce.arc_in[c.id] : ce.patch_in[c.id];
}

bool holds(const std::vector<std::uint32_t>& sorted, std::uint32_t e) {
    return std::binary_search(sorted.begin(), sorted.end(), e);
}

/// One class of identified points and its carriers.
struct ClassCarriers {
    std::vector<std::uint64_t> points;
    std::vector<std::pair<std::uint64_t, CellRef>> carriers;  ///< (point, carrier)
};

/// The violating entity pairs at one class: present in the class, never together in one carrier's closure.
std::vector<std::pair<std::uint32_t, std::uint32_t>> violating_pairs(const CriticalEntities& ce, const ClassCarriers& cc) {
    std::vector<std::uint32_t> present;
    std::set<std::pair<std::uint32_t, std::uint32_t>> joined;
    for (const auto& [pt, c] : cc.carriers) {
        const auto& es = entities_of(ce, c);
        present.insert(present.end(), es.begin(), es.end());
        for (std::size_t x = 0; x < es.size(); ++x)
            for (std::size_t y = x + 1; y < es.size(); ++y) joined.emplace(es[x], es[y]);
    }
    std::sort(present.begin(), present.end());
    present.erase(std::unique(present.begin(), present.end()), present.end());
    std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
    for (std::size_t x = 0; x < present.size(); ++x)
        for (std::size_t y = x + 1; y < present.size(); ++y)
            if (!joined.count({present[x], present[y]})) out.emplace_back(present[x], present[y]);
    return out;
}

/// The first (point, carrier) of the class whose carrier lies in entity e's closure.
std::pair<std::uint64_t, CellRef> carrier_in(const CriticalEntities& ce, const ClassCarriers& cc, std::uint32_t e) {
    for (const auto& pc : cc.carriers)
        if (holds(entities_of(ce, pc.second), e)) return pc;
    return {0, {}};
}

/// Shortest chain of links from point `from` to point `to` inside their class (breadth-first).
void chain(const std::vector<Link>& links, const std::map<std::uint64_t, std::vector<std::uint32_t>>& adj,
           std::uint64_t from, std::uint64_t to, std::vector<std::uint64_t>& pts, std::vector<Block>& via) {
    std::map<std::uint64_t, std::uint32_t> back;  // point -> link it was reached by
    std::vector<std::uint64_t> queue{from};
    back[from] = NONE;
    for (std::size_t q = 0; q < queue.size() && !back.count(to); ++q) {
        const auto it = adj.find(queue[q]);
        if (it == adj.end()) continue;
        for (const std::uint32_t l : it->second) {
            const std::uint64_t o = links[l].a == queue[q] ? links[l].b : links[l].a;
            if (back.emplace(o, l).second) queue.push_back(o);
        }
    }
    pts.assign(1, to);
    via.clear();
    for (std::uint64_t x = to; back.at(x) != NONE;) {
        const Link& l = links[back.at(x)];
        x = l.a == x ? l.b : l.a;
        pts.push_back(x);
        via.push_back(l.block);
    }
    std::reverse(pts.begin(), pts.end());
    std::reverse(via.begin(), via.end());
}

}  // namespace

void point_carriers(const Complex& cx, const PatchPoint& q, std::int64_t w, std::int64_t h, std::vector<CellRef>& out) {
    if (q.i > 0 && q.i < w && q.j > 0 && q.j < h) {
        out.push_back({2, q.p.v});
        return;
    }
    const std::array<bool, 4> on{q.j == 0, q.i == w, q.j == h, q.i == 0};
    const std::array<std::int64_t, 4> offset{q.i, q.j, w - q.i, h - q.j};
    for (int k = 0; k < 4; ++k) {
        if (!on[k]) continue;
        std::int64_t s = 0;
        for (const HalfArc ha : cx.patch_side(q.p, k)) {
            const std::int64_t l = cx.arc_length[ha.arc().v];
            if (s == offset[k]) out.push_back({0, cx.halfarc_from(ha).v});
            if (s < offset[k] && offset[k] < s + l) out.push_back({1, ha.arc().v});
            if (s + l == offset[k]) out.push_back({0, cx.halfarc_to(ha).v});
            s += l;
        }
    }
}

SeparationResult check_separation(const Complex& cx, const CriticalEntities& ce, std::size_t max_violations) {
    SeparationResult res;
    const PointIndex ix(cx);
    res.points = ix.total();
    if (res.points > kMaxSeparationPoints) {
        res.skipped = str("the quantization has ", res.points, " integer patch points, more than the ", kMaxSeparationPoints,
                          " the separation check handles");
        return res;
    }
    UnionFind uf(ix.total());
    const std::vector<Link> links = join_points(cx, ix, uf, res.invalid);
    if (!res.invalid.empty()) return res;

    // classes in order of their smallest point (the root)
    std::vector<std::pair<std::uint64_t, std::uint64_t>> by_class;  // (root, point)
    by_class.reserve(ix.total());
    for (std::uint64_t x = 0; x < ix.total(); ++x) by_class.emplace_back(uf.root(x), x);
    std::sort(by_class.begin(), by_class.end());

    std::set<std::pair<std::uint32_t, std::uint32_t>> reported;
    std::map<std::uint64_t, std::vector<std::uint32_t>> adj;  // built on the first violation
    std::vector<CellRef> cs;
    ClassCarriers cc;
    for (std::size_t k = 0; k < by_class.size();) {
        cc.points.clear();
        cc.carriers.clear();
        std::size_t end = k;
        for (; end < by_class.size() && by_class[end].first == by_class[k].first; ++end) {
            const std::uint64_t x = by_class[end].second;
            const PatchPoint q = ix.point(x);
            cs.clear();
            point_carriers(cx, q, ix.w[q.p.v], ix.h[q.p.v], cs);
            for (const CellRef& c : cs)
                if (!entities_of(ce, c).empty()) cc.carriers.emplace_back(x, c);
            cc.points.push_back(x);
        }
        k = end;
        if (cc.carriers.size() < 2) continue;  // one carrier: all its entities meet where the complex joins them
        for (const auto& [e, f] : violating_pairs(ce, cc)) {
            if (!reported.emplace(e, f).second) continue;
            if (adj.empty())
                for (std::uint32_t l = 0; l < links.size(); ++l) adj[links[l].a].push_back(l), adj[links[l].b].push_back(l);
            SeparationViolation v;
            v.e = e, v.f = f;
            const auto [pe, ceell] = carrier_in(ce, cc, e);
            const auto [pf, cfell] = carrier_in(ce, cc, f);
            v.from_cell = ceell, v.to_cell = cfell;
            std::vector<std::uint64_t> pts;
            chain(links, adj, pe, pf, pts, v.via);
            for (const std::uint64_t x : pts) v.points.push_back(ix.point(x));
            const PatchPoint q0 = v.points.front();
            v.block = v.via.empty() ? cx.patch_block[q0.p.v][0] : v.via.front();
            const BlockNodes bn = block_nodes(cx, v.block);
            v.at = placement(cx, bn, q0.p, v.block).at(q0.i, q0.j);
            res.violations.push_back(std::move(v));
            if (res.violations.size() >= max_violations) return res;
        }
    }
    return res;
}

}  // namespace hexc
