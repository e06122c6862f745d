#include "synth/tmesh_gen.hpp"

#include "complex/critical.hpp"

#include <tetgen.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <stdexcept>

#include "core/str.hpp"

namespace hexc::synth {

namespace {

// ===================================================================================================
// randomness

/// splitmix64's finalizer: decorrelates the per-purpose streams derived from one seed.
std::uint64_t mix(std::uint64_t x) {
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
}

/// One purpose per stream, so switching features on does not change the boxes.
enum class Stream : std::uint64_t { split = 1, features = 2, singular = 3, quantization = 4 };

/// A seeded std::mt19937_64 (whose output the standard fixes) with our own mappings to integers and
/// reals: std::uniform_int_distribution differs across standard libraries, and the generator must not.
class Rng {
public:
    Rng(std::uint64_t seed, Stream s) : g_(mix(seed ^ mix(static_cast<std::uint64_t>(s)))) {}
    /// Uniform in [0, n). Pre: n > 0. Rejection of the top partial bucket: no modulo bias.
    std::uint64_t below(std::uint64_t n) {
        const std::uint64_t max = std::numeric_limits<std::uint64_t>::max();
        const std::uint64_t limit = max - (max % n + 1) % n;
        for (;;) {
            const std::uint64_t x = g_();
            if (x <= limit) return x % n;
        }
    }
    /// Uniform in [0, 1): the top 53 bits.
    double unit() { return static_cast<double>(g_() >> 11) * 0x1p-53; }

private:
    std::mt19937_64 g_;
};

// ===================================================================================================
// integer geometry: every coordinate is an integer number of grid steps

using IPt = std::array<std::int32_t, 3>;
struct IBox {
    IPt lo, hi;
};

std::int64_t volume(const IBox& b) {
    std::int64_t v = 1;
    for (int k = 0; k < 3; ++k) v *= b.hi[k] - b.lo[k];
    return v;
}

/// The two axes after `axis`, cyclically: (axis, u, v) is right-handed, so +u x +v = +axis.
int u_axis(int axis) { return (axis + 1) % 3; }
int v_axis(int axis) { return (axis + 2) % 3; }

/// The point with coordinate c on `axis` and (u, v) on its two following axes.
IPt plane_pt(int axis, std::int32_t c, std::int32_t u, std::int32_t v) {
    IPt p{};
    p[axis] = c;
    p[u_axis(axis)] = u;
    p[v_axis(axis)] = v;
    return p;
}

// ===================================================================================================
// domain and kd-splits

/// The domain's macro cells in macro units (unit cubes of a small grid).
std::vector<IBox> macro_cells(Domain d) {
    std::vector<std::array<int, 2>> cells;
    switch (d) {
        case Domain::box: cells = {{0, 0}}; break;
        case Domain::L: cells = {{0, 0}, {1, 0}, {0, 1}}; break;
        case Domain::U: cells = {{0, 0}, {1, 0}, {2, 0}, {0, 1}, {2, 1}}; break;
        case Domain::frame:
            for (int y = 0; y < 3; ++y)
                for (int x = 0; x < 3; ++x)
                    if (x != 1 || y != 1) cells.push_back({x, y});
            break;
    }
    std::vector<IBox> out;
    for (const auto& c : cells) out.push_back({{c[0], c[1], 0}, {c[0] + 1, c[1] + 1, 1}});
    return out;
}

/// Grid level k (step 2^-k macro units). Fine enough that a tet of the target size spans about two
/// steps (so random splits do not create features much smaller than the tets, which would inflate
/// the count) and that the blocks fit with room to keep splits in the middle half of a box.
int grid_level(const TMeshOptions& opt, std::size_t n_macro) {
    const double tet_edge = std::cbrt(6.0 * std::sqrt(2.0) * static_cast<double>(n_macro) / opt.target_tets);
    int k = 1;
    while (k < 10 && std::ldexp(1.0, -k) > 0.5 * tet_edge) ++k;
    while (k < 10 && static_cast<double>(n_macro) * std::ldexp(1.0, 3 * k) < 16.0 * opt.blocks) ++k;
    return k;
}

/// Pre: `leaves` are the macro cells in grid units; blocks >= leaves.size().
/// Post: `blocks` leaves tiling the same domain. Each step splits the leaf of largest volume (ties: the
/// lowest index) on a random axis at least half as long as its longest, at a random grid coordinate in
/// the middle half of that axis; the lower part keeps the index, the upper part is appended.
/// Always possible: if the largest leaf were one grid cell, all leaves would be, and there are at least
/// 16 * blocks cells (grid_level).
std::vector<IBox> split_boxes(std::vector<IBox> leaves, std::uint32_t blocks, Rng& rng) {
    while (leaves.size() < blocks) {
        std::size_t best = 0;
        for (std::size_t i = 1; i < leaves.size(); ++i)
            if (volume(leaves[i]) > volume(leaves[best])) best = i;
        const IBox x = leaves[best];
        std::array<std::int32_t, 3> ext{};
        for (int k = 0; k < 3; ++k) ext[k] = x.hi[k] - x.lo[k];
        const std::int32_t longest = std::max({ext[0], ext[1], ext[2]});
        std::vector<int> axes;
        for (int k = 0; k < 3; ++k)
            if (ext[k] >= 2 && 2 * ext[k] >= longest) axes.push_back(k);
        if (axes.empty()) throw std::logic_error("split_boxes: the largest leaf is one grid cell");
        const int a = axes[rng.below(axes.size())];
        const std::int32_t q = std::max<std::int32_t>(1, ext[a] / 4);
        const auto s = static_cast<std::int32_t>(x.lo[a] + q + static_cast<std::int32_t>(rng.below(ext[a] - 2 * q + 1)));
        IBox upper = x;
        upper.lo[a] = s;
        leaves[best].hi[a] = s;
        leaves.push_back(upper);
    }
    return leaves;
}

/// Pre: `cells` are the macro cells in grid units. Post: the cells cut by global planes — per axis a
/// random set of distinct grid coordinates strictly inside the domain's bounding box, as many per axis
/// as makes about `blocks` boxes in all — so every box meets its neighbours face to face (a conforming
/// complex: no T-junctions). Boxes are listed cell by cell, then by (x, y, z) slab.
std::vector<IBox> grid_boxes(const std::vector<IBox>& cells, std::uint32_t blocks, Rng& rng) {
    IBox bb = cells.front();
    for (const IBox& c : cells)
        for (int k = 0; k < 3; ++k) bb.lo[k] = std::min(bb.lo[k], c.lo[k]), bb.hi[k] = std::max(bb.hi[k], c.hi[k]);
    // slabs per axis: the cube root of the blocks per macro cell, spread over the axes
    const double per_cell = static_cast<double>(blocks) / static_cast<double>(cells.size());
    std::array<std::vector<std::int32_t>, 3> cuts;
    for (int k = 0; k < 3; ++k) {
        const std::int32_t len = bb.hi[k] - bb.lo[k];
        const double extent = static_cast<double>(len) / static_cast<double>(cells.front().hi[k] - cells.front().lo[k]);
        auto want = static_cast<std::int32_t>(std::lround(std::cbrt(per_cell) * extent)) - 1;
        want = std::clamp<std::int32_t>(want, 0, len - 1);
        std::vector<std::int32_t> all;
        for (std::int32_t c = bb.lo[k] + 1; c < bb.hi[k]; ++c) all.push_back(c);
        for (std::int32_t i = 0; i < want && !all.empty(); ++i) {
            const std::size_t j = rng.below(all.size());
            cuts[k].push_back(all[j]);
            all.erase(all.begin() + static_cast<std::ptrdiff_t>(j));
        }
        std::sort(cuts[k].begin(), cuts[k].end());
    }
    std::vector<IBox> out;
    for (const IBox& c : cells) {
        std::array<std::vector<std::int32_t>, 3> at;
        for (int k = 0; k < 3; ++k) {
            at[k].push_back(c.lo[k]);
            for (const std::int32_t x : cuts[k])
                if (x > c.lo[k] && x < c.hi[k]) at[k].push_back(x);
            at[k].push_back(c.hi[k]);
        }
        for (std::size_t i = 0; i + 1 < at[0].size(); ++i)
            for (std::size_t j = 0; j + 1 < at[1].size(); ++j)
                for (std::size_t l = 0; l + 1 < at[2].size(); ++l)
                    out.push_back({{at[0][i], at[1][j], at[2][l]}, {at[0][i + 1], at[1][j + 1], at[2][l + 1]}});
    }
    return out;
}

// ===================================================================================================
// the T-mesh of a set of boxes

struct Rect {
    std::int32_t u0, u1, v0, v1;
};

[[nodiscard]] std::int64_t area(const Rect& r) {
    return static_cast<std::int64_t>(r.u1 - r.u0) * (r.v1 - r.v0);
}

/// One patch before it has arcs: a rectangle in plane `axis` = c.
struct PatchGeom {
    int axis;
    std::int32_t c;
    Rect r;
    std::uint32_t b0, b1;  ///< b1 NONE on the boundary
    bool neg;              ///< the cycle's normal (out of b0) is -axis: a boundary patch on b0's low side
};

/// Builds the complex of a box tiling: overlay patches, nodes, arcs, frames, boundary flags.
/// Everything is in ordered containers or sorted vectors, so ids are deterministic.
class TMeshBuilder {
public:
    TMeshBuilder(const std::vector<IBox>& boxes, double step) : boxes_(boxes), step_(step) {}

    /// Post: cx holds nodes (sorted by point), arcs, patches (by plane), blocks (= boxes) with frames
    /// and block_patches, and boundary flags.
    void build(Complex& cx);

    [[nodiscard]] Node node_at(const IPt& p) const {
        const auto it = std::lower_bound(nodes.begin(), nodes.end(), p);
        if (it == nodes.end() || *it != p) return Node{};
        return Node{static_cast<std::uint32_t>(it - nodes.begin())};
    }
    /// The sorted node coordinates along the axis-d line through p, or nullptr if no node is on it.
    [[nodiscard]] const std::vector<std::int32_t>* line(int d, std::int32_t u, std::int32_t v) const {
        const auto it = lines_.find({d, u, v});
        return it == lines_.end() ? nullptr : &it->second;
    }

    std::vector<IPt> nodes;                 ///< sorted; index = node id
    std::vector<PatchGeom> patches;         ///< index = patch id
    std::vector<int> arc_axis;              ///< index = arc id
    std::vector<std::array<Arc, 3>> arc_from;  ///< per node and axis: the arc leaving it along + axis
    std::array<std::vector<std::int32_t>, 3> coords;  ///< per axis: sorted distinct box coordinates

private:
    void overlay_planes();
    void collect_nodes_and_lines();
    void add_patch(Complex& cx, std::uint32_t p);
    void fill_frame(Complex& cx, std::uint32_t b) const;
    void mark_boundary(Complex& cx) const;
    /// Nodes on the axis-d line from `from` to coordinate `to` (either direction), both ends included.
    /// Pre: both ends are nodes.
    [[nodiscard]] std::vector<Node> walk(const IPt& from, int d, std::int32_t to) const;
    /// The halfarc from node a to node b, consecutive on an axis-d line; creates the arc (oriented along
    /// + d) on first use.
    HalfArc arc_between(Complex& cx, Node a, Node b, int d);

    const std::vector<IBox>& boxes_;
    double step_;
    std::map<std::array<std::int32_t, 3>, std::vector<std::int32_t>> lines_;  ///< {d, u, v} -> coords
    std::vector<std::array<std::vector<Patch>, 6>> side_patches_;            ///< per box and Dir
};

void TMeshBuilder::overlay_planes() {
    struct Face {
        Rect r;
        std::uint32_t box;
    };
    // per plane: faces of boxes on its - side (box.hi == c) and on its + side (box.lo == c)
    std::map<std::pair<int, std::int32_t>, std::array<std::vector<Face>, 2>> planes;
    for (std::uint32_t b = 0; b < boxes_.size(); ++b) {
        const IBox& x = boxes_[b];
        for (int a = 0; a < 3; ++a) {
            const Face f{{x.lo[u_axis(a)], x.hi[u_axis(a)], x.lo[v_axis(a)], x.hi[v_axis(a)]}, b};
            planes[{a, x.hi[a]}][0].push_back(f);
            planes[{a, x.lo[a]}][1].push_back(f);
        }
    }
    for (const auto& [key, sides] : planes) {
        const auto& [a, c] = key;
        const auto& minus = sides[0];
        const auto& plus = sides[1];
        std::vector<std::int64_t> plus_covered(plus.size(), 0);
        for (const Face& f : minus) {
            std::int64_t covered = 0;
            for (std::size_t j = 0; j < plus.size(); ++j) {
                const Face& g = plus[j];
                const Rect r{std::max(f.r.u0, g.r.u0), std::min(f.r.u1, g.r.u1), std::max(f.r.v0, g.r.v0),
                             std::min(f.r.v1, g.r.v1)};
                if (r.u0 >= r.u1 || r.v0 >= r.v1) continue;
                patches.push_back({a, c, r, f.box, g.box, false});
                covered += area(r);
                plus_covered[j] += area(r);
            }
            if (covered == 0) patches.push_back({a, c, f.r, f.box, NONE, false});
            // NB: macro cells meet face to face, so a box face is wholly interior or wholly boundary
            else if (covered != area(f.r)) throw std::logic_error("tmesh: a box face is partly on the boundary");
        }
        for (std::size_t j = 0; j < plus.size(); ++j) {
            if (plus_covered[j] == 0) patches.push_back({a, c, plus[j].r, plus[j].box, NONE, true});
            else if (plus_covered[j] != area(plus[j].r))
                throw std::logic_error("tmesh: a box face is partly on the boundary");
        }
    }
}

void TMeshBuilder::collect_nodes_and_lines() {
    for (const PatchGeom& g : patches)
        for (const std::int32_t u : {g.r.u0, g.r.u1})
            for (const std::int32_t v : {g.r.v0, g.r.v1}) nodes.push_back(plane_pt(g.axis, g.c, u, v));
    std::sort(nodes.begin(), nodes.end());
    nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
    for (const IPt& p : nodes)
        for (int d = 0; d < 3; ++d) lines_[{d, p[u_axis(d)], p[v_axis(d)]}].push_back(p[d]);
    for (auto& [key, l] : lines_) std::sort(l.begin(), l.end());
    for (const IBox& x : boxes_)
        for (int k = 0; k < 3; ++k) {
            coords[k].push_back(x.lo[k]);
            coords[k].push_back(x.hi[k]);
        }
    for (auto& c : coords) {
        std::sort(c.begin(), c.end());
        c.erase(std::unique(c.begin(), c.end()), c.end());
    }
}

std::vector<Node> TMeshBuilder::walk(const IPt& from, int d, std::int32_t to) const {
    const std::vector<std::int32_t>& l = *line(d, from[u_axis(d)], from[v_axis(d)]);
    const auto i = std::lower_bound(l.begin(), l.end(), from[d]) - l.begin();
    const auto j = std::lower_bound(l.begin(), l.end(), to) - l.begin();
    std::vector<Node> out;
    IPt p = from;
    for (auto k = i;; k += (j >= i ? 1 : -1)) {
        p[d] = l[static_cast<std::size_t>(k)];
        out.push_back(node_at(p));
        if (k == j) break;
    }
    return out;
}

HalfArc TMeshBuilder::arc_between(Complex& cx, Node a, Node b, int d) {
    const bool back = nodes[b.v][d] < nodes[a.v][d];
    const Node lo = back ? b : a, hi = back ? a : b;
    Arc& arc = arc_from[lo.v][d];
    if (!arc.valid()) {
        arc = cx.add_arc(lo, hi);
        cx.arc_param_length[arc.v] = (nodes[hi.v][d] - nodes[lo.v][d]) * step_;
        arc_axis.push_back(d);
    }
    return HalfArc(arc, back);
}

void TMeshBuilder::add_patch(Complex& cx, std::uint32_t p) {
    const PatchGeom& g = patches[p];
    const int ua = u_axis(g.axis), va = v_axis(g.axis);
    // Counter-clockwise about the normal out of b0: +u, +v, -u, -v for normal +axis (u x v = +axis),
    // +v, +u, -v, -u for normal -axis.
    std::array<std::array<std::int32_t, 2>, 4> corner{{{g.r.u0, g.r.v0}, {g.r.u1, g.r.v0}, {g.r.u1, g.r.v1}, {g.r.u0, g.r.v1}}};
    if (g.neg) std::swap(corner[1], corner[3]);
    std::vector<HalfArc> cycle;
    std::array<std::uint8_t, 4> begin{};
    std::array<Dir, 4> dir{};
    for (int k = 0; k < 4; ++k) {
        const auto& s = corner[k];
        const auto& t = corner[(k + 1) % 4];
        const int d = s[0] != t[0] ? ua : va;
        const std::int32_t to = s[0] != t[0] ? t[0] : t[1];
        if (cycle.size() > 255) throw std::runtime_error(str("tmesh: patch ", p, " has more than 255 arcs"));
        begin[k] = static_cast<std::uint8_t>(cycle.size());
        dir[k] = make_dir(d, to < (s[0] != t[0] ? s[0] : s[1]));
        const std::vector<Node> run = walk(plane_pt(g.axis, g.c, s[0], s[1]), d, to);
        for (std::size_t i = 0; i + 1 < run.size(); ++i) cycle.push_back(arc_between(cx, run[i], run[i + 1], d));
    }
    const Patch id = cx.add_patch(std::move(cycle), Block{g.b0}, Block{g.b1}, g.b1 == NONE ? flag_boundary : 0);
    cx.patch_side_begin[id.v] = begin;
    cx.patch_side_dir[id.v] = dir;
    side_patches_[g.b0][static_cast<int>(make_dir(g.axis, g.neg))].push_back(id);
    if (g.b1 != NONE) side_patches_[g.b1][static_cast<int>(make_dir(g.axis, true))].push_back(id);
}

void TMeshBuilder::fill_frame(Complex& cx, std::uint32_t b) const {
    const IBox& x = boxes_[b];
    BlockFrame& f = cx.block_frame[b];
    for (int c = 0; c < 8; ++c) {
        IPt p{};
        for (int k = 0; k < 3; ++k) p[k] = (c >> k) & 1 ? x.hi[k] : x.lo[k];
        f.corner[c] = node_at(p);
    }
    for (int a = 0; a < 3; ++a) {
        const int lo_other = a == 0 ? 1 : 0, hi_other = a == 2 ? 1 : 2;
        for (const bool h1 : {false, true})
            for (const bool h2 : {false, true}) {
                IPt s = x.lo;
                s[lo_other] = h1 ? x.hi[lo_other] : x.lo[lo_other];
                s[hi_other] = h2 ? x.hi[hi_other] : x.lo[hi_other];
                const std::vector<Node> run = walk(s, a, x.hi[a]);
                const int e = block_edge_index(a, h1, h2);
                for (std::size_t i = 0; i + 1 < run.size(); ++i) f.edge_arcs[e].emplace_back(arc_from[run[i].v][a], false);
                f.edge_nodes[e].assign(run.begin() + 1, run.end() - 1);
            }
    }
    for (int s = 0; s < 6; ++s) {
        const int a = s >> 1, ua = u_axis(a), va = v_axis(a);
        f.side_patches[s] = side_patches_[b][s];
        const auto inside = [&](int k, std::int32_t c) { return x.lo[k] < c && c < x.hi[k]; };
        for (const Patch p : f.side_patches[s])
            for (const HalfArc h : cx.patch_arcs[p.v]) {
                const Arc arc = h.arc();
                const int other = arc_axis[arc.v] == ua ? va : ua;  // the in-plane axis the arc is fixed on
                if (inside(other, nodes[cx.arc_node[arc.v][0].v][other])) f.side_arcs[s].push_back(arc);
            }
        std::sort(f.side_arcs[s].begin(), f.side_arcs[s].end());
        f.side_arcs[s].erase(std::unique(f.side_arcs[s].begin(), f.side_arcs[s].end()), f.side_arcs[s].end());
        for (const Arc arc : f.side_arcs[s])
            for (const Node n : cx.arc_node[arc.v])
                if (inside(ua, nodes[n.v][ua]) && inside(va, nodes[n.v][va])) f.side_nodes[s].push_back(n);
        std::sort(f.side_nodes[s].begin(), f.side_nodes[s].end());
        f.side_nodes[s].erase(std::unique(f.side_nodes[s].begin(), f.side_nodes[s].end()), f.side_nodes[s].end());
        for (const Patch p : f.side_patches[s])
            cx.block_patches[b].emplace_back(p, cx.patch_block[p.v][0] == Block{b} ? 0 : 1);
    }
}

void TMeshBuilder::mark_boundary(Complex& cx) const {
    for (std::uint32_t p = 0; p < cx.n_patches(); ++p) {
        if (!cx.is_boundary(Patch{p})) continue;
        cx.block_flags[cx.patch_block[p][0].v] |= flag_boundary;
        for (const HalfArc h : cx.patch_arcs[p]) {
            cx.arc_flags[h.arc().v] |= flag_boundary;
            for (const Node n : cx.arc_node[h.arc().v]) cx.node_flags[n.v] |= flag_boundary;
        }
    }
}

void TMeshBuilder::build(Complex& cx) {
    overlay_planes();
    collect_nodes_and_lines();
    for (std::size_t n = 0; n < nodes.size(); ++n) cx.add_node();
    arc_from.assign(nodes.size(), {Arc{}, Arc{}, Arc{}});
    side_patches_.assign(boxes_.size(), {});
    for (std::size_t b = 0; b < boxes_.size(); ++b) cx.add_block();
    for (std::uint32_t p = 0; p < patches.size(); ++p) add_patch(cx, p);
    for (std::uint32_t b = 0; b < boxes_.size(); ++b) fill_frame(cx, b);
    mark_boundary(cx);
}

// ===================================================================================================
// features and singularities

/// Index of integer coordinate c on axis k. Pre: c is a box coordinate.
std::uint32_t coord_index(const TMeshBuilder& t, int k, std::int32_t c) {
    return static_cast<std::uint32_t>(std::lower_bound(t.coords[k].begin(), t.coords[k].end(), c) - t.coords[k].begin());
}

/// Flags the two coordinates an arc is fixed on.
void flag_arc_coords(const TMeshBuilder& t, const Complex& cx, Arc a, std::uint8_t flag,
                     std::array<std::vector<std::uint8_t>, 3>& coord_flags) {
    const IPt& p = t.nodes[cx.arc_node[a.v][0].v];
    for (int k = 0; k < 3; ++k)
        if (k != t.arc_axis[a.v]) coord_flags[k][coord_index(t, k, p[k])] |= flag;
}

/// Up to `n` distinct random picks among `cand` (in pick order).
template <class T>
std::vector<T> pick(std::vector<T> cand, std::size_t n, Rng& rng) {
    std::vector<T> out;
    while (out.size() < n && !cand.empty()) {
        const std::size_t i = rng.below(cand.size());
        out.push_back(cand[i]);
        cand.erase(cand.begin() + static_cast<std::ptrdiff_t>(i));
    }
    return out;
}

/// Feature surfaces, curves and points as documented in the header. Post: every feature link ends at
/// feature nodes (so its length is separated by the quantization), coord_flags has flag_feature on the
/// plane of each feature patch, the fixed coordinates of each feature arc and all three of each node.
void mark_features(const TMeshBuilder& t, Complex& cx, Rng& rng, std::array<std::vector<std::uint8_t>, 3>& coord_flags) {
    std::set<std::pair<int, std::int32_t>> interior_planes;
    for (const PatchGeom& g : t.patches)
        if (g.b1 != NONE) interior_planes.insert({g.axis, g.c});
    const auto planes = pick(std::vector<std::pair<int, std::int32_t>>(interior_planes.begin(), interior_planes.end()),
                             1 + rng.below(2), rng);
    for (std::uint32_t p = 0; p < cx.n_patches(); ++p) {
        const PatchGeom& g = t.patches[p];
        if (g.b1 == NONE || std::find(planes.begin(), planes.end(), std::pair{g.axis, g.c}) == planes.end()) continue;
        cx.patch_flags[p] |= flag_feature;
        coord_flags[g.axis][coord_index(t, g.axis, g.c)] |= flag_feature;
    }
    // region rims: an arc whose feature patches are not exactly two coplanar ones
    std::vector<std::vector<std::uint32_t>> arc_feature_patches(cx.n_arcs());
    for (std::uint32_t p = 0; p < cx.n_patches(); ++p)
        if (cx.patch_flags[p] & flag_feature)
            for (const HalfArc h : cx.patch_arcs[p]) arc_feature_patches[h.arc().v].push_back(p);
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a) {
        const auto& f = arc_feature_patches[a];
        if (f.empty()) continue;
        const bool inside_region = f.size() == 2 && t.patches[f[0]].axis == t.patches[f[1]].axis &&
                                   t.patches[f[0]].c == t.patches[f[1]].c;
        if (!inside_region) cx.arc_flags[a] |= flag_feature;
    }
    std::vector<Arc> free_arcs;
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a)
        if (!(cx.arc_flags[a] & (flag_boundary | flag_feature))) free_arcs.push_back(Arc{a});
    for (const Arc a : pick(free_arcs, 1 + rng.below(2), rng)) cx.arc_flags[a.v] |= flag_feature;
    // nodes: ends and corners of feature curves, plus one random interior node
    std::vector<std::vector<int>> node_feature_axes(cx.n_nodes());
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a) {
        if (!(cx.arc_flags[a] & flag_feature)) continue;
        flag_arc_coords(t, cx, Arc{a}, flag_feature, coord_flags);
        for (const Node n : cx.arc_node[a]) node_feature_axes[n.v].push_back(t.arc_axis[a]);
    }
    std::vector<Node> free_nodes;
    for (std::uint32_t n = 0; n < cx.n_nodes(); ++n) {
        const auto& ax = node_feature_axes[n];
        if (!ax.empty() && !(ax.size() == 2 && ax[0] == ax[1])) cx.node_flags[n] |= flag_feature;
        if (!(cx.node_flags[n] & (flag_boundary | flag_feature))) free_nodes.push_back(Node{n});
    }
    for (const Node n : pick(free_nodes, 1, rng)) cx.node_flags[n.v] |= flag_feature;
    for (std::uint32_t n = 0; n < cx.n_nodes(); ++n)
        if (cx.node_flags[n] & flag_feature)
            for (int k = 0; k < 3; ++k) coord_flags[k][coord_index(t, k, t.nodes[n][k])] |= flag_feature;
}

/// 1-3 random interior non-feature arcs become singular. Post: coord_flags has flag_singular on their
/// fixed coordinates and on both end coordinates (each is its own critical link: length >= 1).
void mark_singular(const TMeshBuilder& t, Complex& cx, Rng& rng, std::array<std::vector<std::uint8_t>, 3>& coord_flags) {
    std::vector<Arc> free_arcs;
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a)
        if (!(cx.arc_flags[a] & (flag_boundary | flag_feature))) free_arcs.push_back(Arc{a});
    for (const Arc a : pick(free_arcs, 1 + rng.below(3), rng)) {
        cx.arc_flags[a.v] |= flag_singular;
        flag_arc_coords(t, cx, a, flag_singular, coord_flags);
        const int d = t.arc_axis[a.v];
        for (const Node n : cx.arc_node[a.v]) coord_flags[d][coord_index(t, d, t.nodes[n.v][d])] |= flag_singular;
    }
}

// ===================================================================================================
// TetGen

/// TetGen's output, tets as TetGen numbers them.
struct MeshDraft {
    std::vector<Vec3> pos;
    std::vector<std::array<std::uint32_t, 4>> tets;
    std::vector<std::uint32_t> tet_block;
    std::vector<std::pair<std::array<std::uint32_t, 3>, std::uint32_t>> faces;  ///< sorted triple -> patch
};

/// Runs TetGen; its errors (thrown ints in the library build) become std::runtime_error.
void tetrahedralize_or_throw(const std::string& sw, tetgenio& in, tetgenio& out, std::uint32_t n_blocks) {
    std::vector<char> sw_c(sw.begin(), sw.end());
    sw_c.push_back('\0');
    try {
        tetrahedralize(sw_c.data(), &in, &out);
    } catch (...) {
        throw std::runtime_error(str("TetGen failed on a T-mesh of ", n_blocks, " blocks with switches ", sw));
    }
}

/// Pre: mesh from TetGen with -A. Post: every tet has a region attribute: tets left at 0 get the block
/// whose box strictly contains their centroid.
/// NB: TetGen 1.5.0 spreads region attributes before it suppresses the boundary Steiner points that -Y
/// needed for facet recovery; the tets it re-creates then have attribute 0.
void assign_lost_regions(tetgenio& out, const std::vector<LeafBox>& boxes) {
    for (int i = 0; i < out.numberoftetrahedra; ++i) {
        REAL& attr = out.tetrahedronattributelist[i * out.numberoftetrahedronattributes];
        if (attr >= 1) continue;
        Vec3 c = Vec3::Zero();
        for (int k = 0; k < 4; ++k) {
            const int v = out.tetrahedronlist[4 * i + k];
            c += 0.25 * Vec3(out.pointlist[3 * v], out.pointlist[3 * v + 1], out.pointlist[3 * v + 2]);
        }
        for (const LeafBox& b : boxes)
            if ((b.min.array() < c.array()).all() && (c.array() < b.max.array()).all()) attr = b.block.v + 1;
        if (attr < 1) throw std::runtime_error(str("TetGen tet ", i, " has no region and its centroid is in no block"));
    }
}

/// Stage 1: the constrained Delaunay tetrahedralization of the PLC — every patch one facet with marker
/// p + 1 whose polygon is its node cycle, one region with attribute b + 1 per block (seeded at the box
/// center) — without Steiner points left on the boundary (-Y). Pre: node_pos[n] is node n's position.
/// NB: TetGen 1.5.0's facet recovery with boundary Steiner points (plain -p) fails an assertion in
/// fillcavity on some T-mesh PLCs — an abort, not an exception. -pY stays off that path, and refining
/// its output (-r, stage 2) does not take it either.
void tetgen_plc(const std::vector<Vec3>& node_pos, const Complex& cx, const std::vector<LeafBox>& boxes, tetgenio& out) {
    tetgenio in;
    in.firstnumber = 0;
    in.numberofpoints = static_cast<int>(node_pos.size());
    in.pointlist = new REAL[3 * node_pos.size()];
    for (std::size_t i = 0; i < node_pos.size(); ++i)
        for (int k = 0; k < 3; ++k) in.pointlist[3 * i + k] = node_pos[i][k];
    in.numberoffacets = static_cast<int>(cx.n_patches());
    in.facetlist = new tetgenio::facet[cx.n_patches()];
    in.facetmarkerlist = new int[cx.n_patches()];
    for (std::uint32_t p = 0; p < cx.n_patches(); ++p) {
        tetgenio::facet& f = in.facetlist[p];
        tetgenio::init(&f);
        f.numberofpolygons = 1;
        f.polygonlist = new tetgenio::polygon[1];
        tetgenio::init(&f.polygonlist[0]);
        const auto& cyc = cx.patch_arcs[p];
        f.polygonlist[0].numberofvertices = static_cast<int>(cyc.size());
        f.polygonlist[0].vertexlist = new int[cyc.size()];
        for (std::size_t j = 0; j < cyc.size(); ++j) f.polygonlist[0].vertexlist[j] = static_cast<int>(cx.halfarc_from(cyc[j]).v);
        in.facetmarkerlist[p] = static_cast<int>(p + 1);
    }
    in.numberofregions = static_cast<int>(boxes.size());
    in.regionlist = new REAL[5 * boxes.size()];
    for (std::size_t b = 0; b < boxes.size(); ++b) {
        const Vec3 seed = 0.5 * (boxes[b].min + boxes[b].max);
        for (int k = 0; k < 3; ++k) in.regionlist[5 * b + k] = seed[k];
        in.regionlist[5 * b + 3] = static_cast<REAL>(b + 1);
        in.regionlist[5 * b + 4] = 0;
    }
    tetrahedralize_or_throw("pYAQ", in, out, cx.n_blocks());
    assign_lost_regions(out, boxes);
}

/// Stage 2: refines the stage-1 mesh with `sw` (-r ... ) and reads the result. Throws std::runtime_error
/// if a tet has no region or a face no patch marker.
MeshDraft tetgen_refine(tetgenio& coarse, const std::string& sw, const Complex& cx) {
    tetgenio out;
    tetrahedralize_or_throw(sw, coarse, out, cx.n_blocks());
    if (out.numberofcorners != 4 || out.numberoftetrahedronattributes < 1 || out.trifacemarkerlist == nullptr)
        throw std::runtime_error(str("TetGen output lacks tets, region attributes or face markers (switches ", sw, ")"));
    MeshDraft d;
    d.pos.resize(static_cast<std::size_t>(out.numberofpoints));
    for (int i = 0; i < out.numberofpoints; ++i)
        d.pos[i] = Vec3(out.pointlist[3 * i], out.pointlist[3 * i + 1], out.pointlist[3 * i + 2]);
    d.tets.resize(static_cast<std::size_t>(out.numberoftetrahedra));
    d.tet_block.resize(d.tets.size());
    for (int i = 0; i < out.numberoftetrahedra; ++i) {
        for (int k = 0; k < 4; ++k) d.tets[i][k] = static_cast<std::uint32_t>(out.tetrahedronlist[4 * i + k]);
        const double attr = out.tetrahedronattributelist[i * out.numberoftetrahedronattributes];
        if (!(attr >= 1 && attr <= static_cast<double>(cx.n_blocks())))
            throw std::runtime_error(str("TetGen tet ", i, " has region attribute ", attr, ": not in a block"));
        d.tet_block[i] = static_cast<std::uint32_t>(attr) - 1;
    }
    for (int i = 0; i < out.numberoftrifaces; ++i) {
        const int marker = out.trifacemarkerlist[i];
        if (marker < 1 || marker > static_cast<int>(cx.n_patches()))
            throw std::runtime_error(str("TetGen face ", i, " has marker ", marker, ": not on a patch"));
        std::array<std::uint32_t, 3> k{};
        for (int j = 0; j < 3; ++j) k[j] = static_cast<std::uint32_t>(out.trifacelist[3 * i + j]);
        std::sort(k.begin(), k.end());
        d.faces.push_back({k, static_cast<std::uint32_t>(marker - 1)});
    }
    std::sort(d.faces.begin(), d.faces.end());
    return d;
}

/// x in fixed notation with enough digits for any -a bound we make (TetGen's switch parser wants no
/// exponent).
std::string fixed(double x) { return str(std::fixed, std::setprecision(17), x); }

/// TetGen with -a calibrated towards the target count. -q meshes average about half the bound per tet,
/// so the first run uses 2.1 V / T. The count responds to the bound roughly as a power law, but in
/// steps (the dyadic geometry makes plateaus) and above a floor that small blocks force, so later runs
/// take a secant step in log-log (slope clamped to [-2, -0.5]; -1 for the first rescale). Keeps the run
/// closest to the target in log ratio; stops within 10%, after 4 runs, or when a run does not get
/// closer.
MeshDraft calibrated_tetgen(const std::vector<Vec3>& node_pos, const Complex& cx, double domain_volume,
                            const TMeshOptions& opt, TMeshInfo& info) {
    tetgenio coarse;
    tetgen_plc(node_pos, cx, info.boxes, coarse);
    const double target = opt.target_tets;
    double log_vol = std::log(2.1 * domain_volume / target), prev_log_vol = 0, prev_log_n = 0;
    MeshDraft best;
    double best_err = std::numeric_limits<double>::infinity();
    for (int run = 0; run < 4; ++run) {
        const std::string sw = str("rq", opt.radius_edge, "a", fixed(std::exp(log_vol)), "AQ");
        MeshDraft d = tetgen_refine(coarse, sw, cx);
        ++info.tetgen_runs;
        const double log_n = std::log(static_cast<double>(d.tets.size()));
        const double err = std::abs(log_n - std::log(target));
        const bool closer = err < best_err - 0.02;
        if (err < best_err) {
            best_err = err;
            best = std::move(d);
            info.switches = sw;
        }
        if (best_err < std::log(1.1) || (run > 0 && !closer)) break;
        double slope = -1;
        if (run > 0 && log_vol != prev_log_vol) slope = std::clamp((log_n - prev_log_n) / (log_vol - prev_log_vol), -2.0, -0.5);
        prev_log_vol = log_vol;
        prev_log_n = log_n;
        log_vol += (std::log(target) - log_n) / slope;
    }
    return best;
}

// ===================================================================================================
// the embedding

/// Integer grid point of p, if p is exactly on the grid.
bool grid_point(const Vec3& p, double step, IPt& out) {
    for (int k = 0; k < 3; ++k) {
        const double g = p[k] / step;  // exact: step is a power of two
        if (g != std::floor(g) || std::abs(g) > 1e9) return false;
        out[k] = static_cast<std::int32_t>(g);
    }
    return true;
}

/// Pre: draft from TetGen. Post: every tet positive (TetGen's orientation flipped where needed, by the
/// exact predicate on TetGen's own positions), then every vertex of a patch face exactly on its plane.
/// Returns the number of snapped vertices. The snap comes after orienting, so a snap that inverted a
/// tet is caught by from_arrays' reject.
std::uint32_t orient_and_snap(MeshDraft& d, const TMeshBuilder& t, double step) {
    for (auto& q : d.tets) {
        const int o = orient3d(d.pos[q[0]], d.pos[q[1]], d.pos[q[2]], d.pos[q[3]]);
        if (o == 0) throw std::runtime_error("TetGen produced a flat tet");
        if (o < 0) std::swap(q[2], q[3]);
    }
    std::vector<std::uint8_t> snapped(d.pos.size(), 0);
    for (const auto& [k, p] : d.faces) {
        const PatchGeom& g = t.patches[p];
        const double c = g.c * step;
        for (const std::uint32_t v : k)
            if (d.pos[v][g.axis] != c) {
                d.pos[v][g.axis] = c;
                snapped[v] = 1;
            }
    }
    return static_cast<std::uint32_t>(std::count(snapped.begin(), snapped.end(), 1));
}

/// Post: tet blocks, halfpatches (the half-face in a tet of patch_block[p][0] gets side 0), node
/// vertices. Throws if a TetGen face marker disagrees with the blocks on its sides or a node has no
/// vertex.
void embed_cells(Model& md, const MeshDraft& d, const TMeshBuilder& t, double step) {
    const TetMesh& m = md.mesh;
    const Complex& cx = md.cx;
    for (std::uint32_t i = 0; i < d.tets.size(); ++i) md.emb.set_block(Tet{i}, Block{d.tet_block[i]});
    std::size_t side0 = 0;
    for (std::uint32_t i = 0; i < d.tets.size(); ++i)
        for (int lf = 0; lf < 4; ++lf) {
            const HalfFace h = hf(Tet{i}, lf);
            const auto v = m.hf_verts(h);
            std::array<std::uint32_t, 3> k{v[0].v, v[1].v, v[2].v};
            std::sort(k.begin(), k.end());
            const auto it = std::lower_bound(d.faces.begin(), d.faces.end(), std::pair{k, std::uint32_t{0}});
            if (it == d.faces.end() || it->first != k) continue;
            const std::uint32_t p = it->second;
            const Block b{d.tet_block[i]};
            const int side = cx.patch_block[p][0] == b ? 0 : 1;
            if (cx.patch_block[p][side] != b)
                throw std::runtime_error(str("TetGen face of patch ", p, " is in tet ", i, " of block ", b.v,
                                             ", which is not a side of the patch"));
            if (side == 0) {
                md.emb.set_halfpatch(m, h, HalfPatch(Patch{p}, 0));
                ++side0;
            }
        }
    if (side0 != d.faces.size())
        throw std::runtime_error(str(d.faces.size() - side0, " TetGen patch faces are not faces of the mesh"));
    std::vector<std::uint8_t> seen(cx.n_nodes(), 0);
    for (std::uint32_t v = 0; v < m.n_verts(); ++v) {
        IPt g;
        if (!grid_point(m.pos(Vert{v}), step, g)) continue;
        const Node n = t.node_at(g);
        if (!n.valid()) continue;
        md.emb.set_node(Vert{v}, n);
        ++seen[n.v];
    }
    for (std::uint32_t n = 0; n < cx.n_nodes(); ++n)
        if (seen[n] != 1) throw std::runtime_error(str("node ", n, " has ", int{seen[n]}, " vertices"));
}

/// Post: every mesh edge lying exactly on an arc's segment is tagged with it. An edge is on arc a when
/// it is parallel to an axis d, its other two coordinates are those of a line of nodes, and it lies
/// between two consecutive nodes of that line joined by an arc.
void embed_arcs(Model& md, const TMeshBuilder& t, double step) {
    const TetMesh& m = md.mesh;
    for (std::uint32_t e = 0; e < m.n_edges(); ++e) {
        const Vec3& p = m.pos(m.edge_v(Edge{e}, 0));
        const Vec3& q = m.pos(m.edge_v(Edge{e}, 1));
        int d = -1, n_diff = 0;
        for (int k = 0; k < 3; ++k)
            if (p[k] != q[k]) d = k, ++n_diff;
        if (n_diff != 1) continue;
        const double gu = p[u_axis(d)] / step, gv = p[v_axis(d)] / step;
        if (gu != std::floor(gu) || gv != std::floor(gv)) continue;
        const auto u = static_cast<std::int32_t>(gu), v = static_cast<std::int32_t>(gv);
        const std::vector<std::int32_t>* l = t.line(d, u, v);
        if (!l) continue;
        const double lo = std::min(p[d], q[d]) / step, hi = std::max(p[d], q[d]) / step;
        // the last node at or below lo
        const auto it = std::upper_bound(l->begin(), l->end(), lo, [](double x, std::int32_t c) { return x < c; });
        if (it == l->begin() || it == l->end() || hi > *it) continue;
        IPt n_pt{};
        n_pt[d] = *(it - 1);
        n_pt[u_axis(d)] = u;
        n_pt[v_axis(d)] = v;
        const Arc a = t.arc_from[t.node_at(n_pt).v][d];
        if (a.valid()) md.emb.set_arc(Edge{e}, a);
    }
}

/// The topological cross-check of embed_arcs: an edge is on an arc exactly when the patch faces around
/// it are neither none nor two faces of one patch (the face markers are TetGen's, so this does not
/// depend on coordinates). Also: every arc has an edge, every patch a face, every block a tet.
void verify_embedding(const Model& md) {
    const TetMesh& m = md.mesh;
    const Complex& cx = md.cx;
    std::vector<std::uint32_t> count(m.n_edges(), 0), first(m.n_edges(), NONE);
    std::vector<std::uint8_t> multi(m.n_edges(), 0);
    std::vector<std::uint32_t> patch_faces(cx.n_patches(), 0), block_tets(cx.n_blocks(), 0), arc_edges(cx.n_arcs(), 0);
    for (std::uint32_t h = 0; h < 4 * m.n_tets(); ++h) {
        const HalfPatch hp = md.emb.halfpatch_of(HalfFace{h});
        if (!hp.valid() || hp.side() != 0) continue;
        ++patch_faces[hp.patch().v];
        for (const std::uint8_t le : local::face_edge[lf_of(HalfFace{h})]) {
            const Edge e = m.edge(tet_of(HalfFace{h}), le);
            ++count[e.v];
            if (first[e.v] == NONE) first[e.v] = hp.patch().v;
            else if (first[e.v] != hp.patch().v) multi[e.v] = 1;
        }
    }
    for (std::uint32_t e = 0; e < m.n_edges(); ++e) {
        const bool expect = count[e] != 0 && !(count[e] == 2 && !multi[e]);
        const Arc a = md.emb.arc_of(Edge{e});
        if (expect != a.valid())
            throw std::runtime_error(str("edge ", e, " (", count[e], " patch faces) ", a.valid() ? "is" : "is not",
                                         " on an arc by geometry, but the face markers say otherwise"));
        if (a.valid()) ++arc_edges[a.v];
    }
    for (std::uint32_t t = 0; t < m.n_tets(); ++t) ++block_tets[md.emb.block_of(Tet{t}).v];
    for (std::uint32_t p = 0; p < cx.n_patches(); ++p)
        if (patch_faces[p] == 0) throw std::runtime_error(str("patch ", p, " has no face"));
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a)
        if (arc_edges[a] == 0) throw std::runtime_error(str("arc ", a, " has no edge"));
    for (std::uint32_t b = 0; b < cx.n_blocks(); ++b)
        if (block_tets[b] == 0) throw std::runtime_error(str("block ", b, " has no tet"));
}

/// Post: Model::feature_* list the images of the feature nodes, arcs and patches, in id order.
void collect_feature_images(Model& md) {
    const TetMesh& m = md.mesh;
    const Complex& cx = md.cx;
    for (std::uint32_t v = 0; v < m.n_verts(); ++v) {
        const Node n = md.emb.node_of(Vert{v});
        if (n.valid() && (cx.node_flags[n.v] & flag_feature)) md.feature_verts.push_back(Vert{v});
    }
    for (std::uint32_t e = 0; e < m.n_edges(); ++e) {
        const Arc a = md.emb.arc_of(Edge{e});
        if (a.valid() && (cx.arc_flags[a.v] & flag_feature)) md.feature_edges.push_back(Edge{e});
    }
    for (std::uint32_t h = 0; h < 4 * m.n_tets(); ++h) {
        const HalfPatch hp = md.emb.halfpatch_of(HalfFace{h});
        if (hp.valid() && hp.side() == 0 && (cx.patch_flags[hp.patch().v] & flag_feature))
            md.feature_faces.push_back(HalfFace{h});
    }
}

/// Pre: the mesh of draft d. Post: the model of that mesh with complex cx embedded (cells, arcs,
/// rebuilt counters and anchors, cross-checked) and the feature images collected; no listener attached.
std::unique_ptr<Model> embedded_model(const MeshDraft& d, Complex cx, const TMeshBuilder& t, double step) {
    TetMesh mesh;
    try {
        mesh = TetMesh::from_arrays(d.pos, d.tets, {}, OrientationPolicy::reject);
    } catch (const MeshError& e) {
        throw std::runtime_error(str("the TetGen mesh of the T-mesh is not valid: ", e.what()));
    }
    auto md = make_model(std::move(mesh));
    md->cx = std::move(cx);
    md->cx.rebuild_incidence();
    mark_critical(md->cx);
    md->emb.fit_cells();
    embed_cells(*md, d, t, step);
    embed_arcs(*md, t, step);
    md->emb.rebuild(md->mesh);
    verify_embedding(*md);
    collect_feature_images(*md);
    return md;
}

/// Post: the TMeshInfo of the built T-mesh: coordinates, boundary coordinate flags, node coordinates,
/// boxes (the TetGen fields stay empty).
TMeshInfo describe(const TMeshBuilder& t, const std::vector<IBox>& boxes, double step) {
    TMeshInfo info;
    info.grid_step = step;
    for (int k = 0; k < 3; ++k) {
        for (const std::int32_t c : t.coords[k]) info.coords[k].push_back(c * step);
        info.coord_flags[k].assign(t.coords[k].size(), 0);
    }
    for (const PatchGeom& g : t.patches)
        if (g.b1 == NONE) info.coord_flags[g.axis][coord_index(t, g.axis, g.c)] |= flag_boundary;
    for (const IPt& p : t.nodes)
        info.node_coord.push_back({coord_index(t, 0, p[0]), coord_index(t, 1, p[1]), coord_index(t, 2, p[2])});
    for (std::uint32_t b = 0; b < boxes.size(); ++b) {
        const Vec3 lo(boxes[b].lo[0] * step, boxes[b].lo[1] * step, boxes[b].lo[2] * step);
        const Vec3 hi(boxes[b].hi[0] * step, boxes[b].hi[1] * step, boxes[b].hi[2] * step);
        info.boxes.push_back({lo, hi, Block{b}});
    }
    return info;
}

/// One axis of random_quantization: map[0] = 0, then increments of 0 (probability zero_probability) or
/// 1..3; an increment that would make a flagged coordinate meet the previous flagged one is redrawn
/// from 1..3. Post: non-decreasing, and strictly increasing over the flagged coordinates.
std::vector<std::int32_t> quantize_axis(const std::vector<std::uint8_t>& flags, Rng& rng, double zero_probability) {
    std::vector<std::int32_t> map(flags.size(), 0);
    std::int32_t last_flagged = std::numeric_limits<std::int32_t>::min();
    for (std::size_t i = 0; i < flags.size(); ++i) {
        const std::int32_t prev = i > 0 ? map[i - 1] : 0;
        std::int32_t inc = 0;
        if (i > 0) inc = rng.unit() < zero_probability ? 0 : 1 + static_cast<std::int32_t>(rng.below(3));
        if (flags[i] && inc == 0 && prev == last_flagged) inc = 1 + static_cast<std::int32_t>(rng.below(3));
        map[i] = prev + inc;
        if (flags[i]) last_flagged = map[i];
    }
    return map;
}

}  // namespace

const char* to_string(Domain d) {
    switch (d) {
        case Domain::box: return "box";
        case Domain::L: return "L";
        case Domain::U: return "U";
        case Domain::frame: return "frame";
    }
    return "?";
}

namespace {

/// The hand-made boxes of TMeshOptions::boxes, each non-empty on every axis.
std::vector<IBox> explicit_boxes(const TMeshOptions& opt) {
    std::vector<IBox> out;
    for (const auto& b : opt.boxes) {
        IBox x{{b[0], b[1], b[2]}, {b[3], b[4], b[5]}};
        for (int k = 0; k < 3; ++k)
            if (x.lo[k] >= x.hi[k]) throw std::invalid_argument(str("generate_tmesh: box ", out.size(), " is empty along axis ", k));
        for (std::size_t j = 0; j < out.size(); ++j) {
            bool apart = false;
            for (int k = 0; k < 3; ++k) apart = apart || x.hi[k] <= out[j].lo[k] || out[j].hi[k] <= x.lo[k];
            if (!apart) throw std::invalid_argument(str("generate_tmesh: boxes ", j, " and ", out.size(), " overlap"));
        }
        out.push_back(x);
    }
    return out;
}

}  // namespace

GeneratedTMesh generate_tmesh(const TMeshOptions& opt) {
    const bool hand_made = !opt.boxes.empty();
    std::vector<IBox> cells = hand_made ? explicit_boxes(opt) : macro_cells(opt.domain);
    if (!hand_made && (opt.blocks < cells.size() || opt.blocks > 100000))
        throw std::invalid_argument(str("generate_tmesh: blocks must be in [", cells.size(), ", 100000] for domain ",
                                        to_string(opt.domain), ", got ", opt.blocks));
    if (opt.target_tets < 1 || !(opt.radius_edge > 1.0))
        throw std::invalid_argument("generate_tmesh: target_tets must be >= 1 and radius_edge > 1");
    const int level = hand_made ? 0 : grid_level(opt, cells.size());
    const double step = std::ldexp(1.0, -level);
    for (IBox& c : cells)
        for (int k = 0; k < 3; ++k) c.lo[k] <<= level, c.hi[k] <<= level;
    Rng split_rng(opt.seed, Stream::split);
    const std::vector<IBox> boxes = hand_made        ? cells
                                    : opt.conforming ? grid_boxes(cells, opt.blocks, split_rng)
                                                     : split_boxes(std::move(cells), opt.blocks, split_rng);

    Complex cx;
    TMeshBuilder t(boxes, step);
    t.build(cx);
    GeneratedTMesh out;
    out.info = describe(t, boxes, step);
    if (opt.features) {
        Rng rng(opt.seed, Stream::features);
        mark_features(t, cx, rng, out.info.coord_flags);
    }
    if (opt.singular) {
        Rng rng(opt.seed, Stream::singular);
        mark_singular(t, cx, rng, out.info.coord_flags);
    }
    std::vector<Vec3> node_pos;
    for (const IPt& p : t.nodes) node_pos.emplace_back(p[0] * step, p[1] * step, p[2] * step);
    double domain_volume = 0;
    for (const LeafBox& b : out.info.boxes) domain_volume += (b.max - b.min).prod();
    MeshDraft d = calibrated_tetgen(node_pos, cx, domain_volume, opt, out.info);
    out.info.snapped_verts = orient_and_snap(d, t, step);
    out.model = embedded_model(d, std::move(cx), t, step);
    out.model->mesh.listener = opt.attach_embedding ? &out.model->emb : nullptr;
    return out;
}

void random_quantization(const TMeshInfo& info, Complex& cx, std::uint64_t seed, double zero_probability) {
    Rng rng(seed, Stream::quantization);
    std::array<std::vector<std::int32_t>, 3> map;
    for (int k = 0; k < 3; ++k) map[k] = quantize_axis(info.coord_flags[k], rng, zero_probability);
    quantization_from_maps(info, cx, map);
}

void quantization_from_maps(const TMeshInfo& info, Complex& cx, const std::array<std::vector<std::int32_t>, 3>& map) {
    for (int k = 0; k < 3; ++k)
        if (map[k].size() != info.coords[k].size())
            throw std::invalid_argument(str("quantization_from_maps: axis ", k, " has ", info.coords[k].size(),
                                            " coordinates, the map ", map[k].size()));
    for (std::uint32_t a = 0; a < cx.n_arcs(); ++a) {
        const auto& c0 = info.node_coord[cx.arc_node[a][0].v];
        const auto& c1 = info.node_coord[cx.arc_node[a][1].v];
        std::int32_t len = 0;
        for (int k = 0; k < 3; ++k) len += std::abs(map[k][c1[k]] - map[k][c0[k]]);
        cx.arc_length[a] = len;
    }
}

}  // namespace hexc::synth
