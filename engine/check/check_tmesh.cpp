#include "check/check_tmesh.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <map>

#include "check/report.hpp"
#include "core/str.hpp"

namespace hexc {

namespace {

constexpr const char* kRules[] = {
    "store.size",  "arc.node",      "patch.arc",    "patch.block", "patch.sides",    "block.corner",
    "patch.cycle", "block.patches", "patch.dirs",   "arc.used",    "node.used",      "incidence.up", "arc.dir",
    "block.edge",  "block.side",    "block.tiling", "quant.unset", "quant.negative", "quant.patch",
    "quant.block", "zero.arc",      "zero.patch",   "zero.block",  "dead.ref",
};

using check_detail::Reporter;

// ---------------------------------------------------------------------------------------------------
// Directions and the block frame's geometry
// ---------------------------------------------------------------------------------------------------

[[nodiscard]] bool valid_dir(Dir d) {
    return static_cast<int>(d) < 6;
}

/// a x b for signed axes; none when they are parallel or unset.
[[nodiscard]] Dir cross(Dir a, Dir b) {
    if (!valid_dir(a) || !valid_dir(b) || axis(a) == axis(b)) return Dir::none;
    const int c = 3 - axis(a) - axis(b);
    const bool cyclic = (axis(b) - axis(a) + 3) % 3 == 1;  // (a, b, c) is a rotation of (U, V, W)
    return make_dir(c, negative(a) != negative(b) ? cyclic : !cyclic);
}

/// Direction d of patch_block[p][0]'s frame, in the frame of patch_block[p][1]: the patch's transition
/// rotation (Complex::patch_rotation; the identity where both blocks share a chart). The one place
/// transitions enter the checker. Pre: phase 1 validated the rotation id.
[[nodiscard]] Dir across_patch(const Complex& c, Patch p, Dir d) {
    return rotate(c.patch_rotation[p.v], d);
}

/// Direction d (given in the frame of patch_block[p][0], as patch_side_dir is) in block patch_block[p][j]'s.
[[nodiscard]] Dir in_frame(const Complex& c, Patch p, int j, Dir d) {
    return j == 0 || !valid_dir(d) ? d : across_patch(c, p, d);
}

/// Outward normal of block patch_block[p][j] through p, in that block's frame; none if p's directions
/// are malformed. Halfpatch 0's cycle is counter-clockwise about the normal out of block 0.
[[nodiscard]] Dir outward_normal(const Complex& c, Patch p, int j) {
    const Dir n0 = cross(c.patch_side_dir[p.v][0], c.patch_side_dir[p.v][1]);
    if (n0 == Dir::none) return n0;
    return j == 0 ? n0 : flip(in_frame(c, p, 1, n0));
}

/// Block edge idx (complex.hpp: 4*axis + 2*hi(lower other axis) + hi(higher other axis)).
struct EdgeAxes {
    int axis, lo_other, hi_other;
    bool lo_hi, hi_hi;
};
[[nodiscard]] EdgeAxes edge_axes(int idx) {
    const int a = idx / 4;
    return {a, a == 0 ? 1 : 0, a == 2 ? 1 : 2, (idx & 2) != 0, (idx & 1) != 0};
}
/// The corner a block edge starts (end = false) or ends at, in + axis order.
[[nodiscard]] int edge_corner(int idx, bool end) {
    const EdgeAxes e = edge_axes(idx);
    return (e.lo_hi ? 1 << e.lo_other : 0) | (e.hi_hi ? 1 << e.hi_other : 0) | (end ? 1 << e.axis : 0);
}

/// The halfarcs of the 4 edge runs bounding side n of a block, each oriented counter-clockwise about n
/// (at the run with in-plane outward normal m, the loop runs along n x m). Unordered.
[[nodiscard]] std::vector<HalfArc> side_boundary(const BlockFrame& f, Dir n) {
    std::vector<HalfArc> out;
    const int a = axis(n);
    for (const int e : {(a + 1) % 3, (a + 2) % 3}) {
        const int o = 3 - a - e;  // the other in-plane axis: which of the two runs along e
        for (const bool hi_o : {false, true}) {
            const bool hi_a = !negative(n);
            const int idx = block_edge_index(e, std::min(a, o) == a ? hi_a : hi_o, std::max(a, o) == a ? hi_a : hi_o);
            const bool forward = cross(n, make_dir(o, !hi_o)) == make_dir(e, false);
            const auto& run = f.edge_arcs[static_cast<std::size_t>(idx)];
            if (forward)
                out.insert(out.end(), run.begin(), run.end());
            else
                for (auto it = run.rbegin(); it != run.rend(); ++it) out.push_back(it->opp());
        }
    }
    return out;
}

[[nodiscard]] std::string name(HalfArc h) {
    return str("arc ", h.arc().v, h.reversed() ? " (reversed)" : "");
}

template <class T>
[[nodiscard]] std::vector<T> sorted(std::vector<T> v) {
    std::sort(v.begin(), v.end());
    return v;
}

template <class T>
[[nodiscard]] std::vector<T> sorted_unique(std::vector<T> v) {
    v = sorted(std::move(v));
    v.erase(std::unique(v.begin(), v.end()), v.end());
    return v;
}

// ---------------------------------------------------------------------------------------------------
// Phase 1: ids
// ---------------------------------------------------------------------------------------------------

bool check_sizes(const Complex& c, Reporter& rep) {
    const std::size_t A = c.n_arcs(), P = c.n_patches(), B = c.n_blocks();
    if (c.arc_flags.size() != A || c.arc_length.size() != A || c.arc_param_length.size() != A)
        if (rep("store.size", "arc arrays: arc_node ", A, ", arc_flags ", c.arc_flags.size(), ", arc_length ",
                c.arc_length.size(), ", arc_param_length ", c.arc_param_length.size()))
            return true;
    if (c.patch_block.size() != P || c.patch_side_begin.size() != P || c.patch_side_dir.size() != P ||
        c.patch_flags.size() != P || c.patch_rotation.size() != P)
        if (rep("store.size", "patch arrays: patch_arcs ", P, ", patch_block ", c.patch_block.size(),
                ", patch_side_begin ", c.patch_side_begin.size(), ", patch_side_dir ", c.patch_side_dir.size(),
                ", patch_flags ", c.patch_flags.size(), ", patch_rotation ", c.patch_rotation.size()))
            return true;
    if (c.block_frame.size() != B || c.block_flags.size() != B)
        if (rep("store.size", "block arrays: block_patches ", B, ", block_frame ", c.block_frame.size(),
                ", block_flags ", c.block_flags.size()))
            return true;
    return false;
}

bool check_arc_ids(const Complex& c, Reporter& rep) {
    for (std::uint32_t a = 0; a < c.n_arcs(); ++a) {
        if (!c.alive(Arc{a})) continue;
        for (int i = 0; i < 2; ++i) {
            if (c.arc_node[a][i].v >= c.n_nodes() &&
                rep("arc.node", "arc ", a, ": end ", i, " is node ", c.arc_node[a][i].v, " of ", c.n_nodes()))
                return true;
            if (c.arc_node[a][i].v < c.n_nodes() && !c.alive(c.arc_node[a][i]) &&
                rep("dead.ref", "arc ", a, ": end ", i, " is the deleted node ", c.arc_node[a][i].v))
                return true;
        }
    }
    return false;
}

/// Pre: sizes agree.
bool check_patch_ids(const Complex& c, Patch p, bool degenerate, Reporter& rep) {
    const auto& cyc = c.patch_arcs[p.v];
    if (cyc.empty() && rep("patch.arc", "patch ", p.v, ": empty cycle")) return true;
    for (std::size_t i = 0; i < cyc.size(); ++i) {
        if (cyc[i].arc().v >= c.n_arcs() &&
            rep("patch.arc", "patch ", p.v, ": cycle entry ", i, " is arc ", cyc[i].arc().v, " of ", c.n_arcs()))
            return true;
        if (cyc[i].arc().v < c.n_arcs() && !c.alive(cyc[i].arc()) &&
            rep("dead.ref", "patch ", p.v, ": cycle entry ", i, " is the deleted arc ", cyc[i].arc().v))
            return true;
    }
    const auto& pb = c.patch_block[p.v];
    for (int j = 0; j < 2; ++j) {
        if (pb[j].valid() && pb[j].v >= c.n_blocks() &&
            rep("patch.block", "patch ", p.v, ": side ", j, " is block ", pb[j].v, " of ", c.n_blocks()))
            return true;
        if (pb[j].valid() && pb[j].v < c.n_blocks() && !c.alive(pb[j]) &&
            rep("dead.ref", "patch ", p.v, ": side ", j, " faces the deleted block ", pb[j].v))
            return true;
    }
    if (!pb[0].valid() && rep("patch.block", "patch ", p.v, ": no block on side 0 (blocks {NONE, ",
                              pb[1].valid() ? str(pb[1].v) : "NONE", "}); a boundary patch is {b, NONE}"))
        return true;
    // The transition between the two blocks' frames: a cube rotation, the identity when there is no block 1.
    const RotId r = c.patch_rotation[p.v];
    if (r >= 24 && rep("patch.block", "patch ", p.v, ": transition rotation ", int{r}, " is not one of the 24 cube rotations"))
        return true;
    if (r < 24 && r != kRotIdentity && !pb[1].valid() &&
        rep("patch.block", "patch ", p.v, ": boundary patch with transition rotation ", rot_name(r), " (no block 1 to map to)"))
        return true;
    // Side k starts at begin[k]; the starts must be distinct and met in order walking the cycle once.
    // While a complex is being collapsed (degenerate), a side may be empty (equal starts): the four
    // sides must still wind exactly once around the cycle, and at least two must hold arcs.
    const auto& b = c.patch_side_begin[p.v];
    const std::size_t n = cyc.size();
    bool ok = n > 0;
    for (int k = 0; k < 4 && ok; ++k) ok = b[k] < n;
    if (ok && !degenerate) {
        for (int k = 1; k < 4 && ok; ++k) ok = (b[k] + n - b[0]) % n > (b[k - 1] + n - b[0]) % n;
    } else if (ok) {
        std::size_t wind = 0;
        int non_empty = 0;
        for (int k = 0; k < 4; ++k) {
            const std::size_t len = (b[(k + 1) % 4] + n - b[k]) % n;
            wind += len;
            non_empty += len > 0;
        }
        ok = wind == n && non_empty >= 2;
    }
    if (!ok && rep("patch.sides", "patch ", p.v, ": side begins ", int{b[0]}, " ", int{b[1]}, " ", int{b[2]}, " ",
                   int{b[3]}, degenerate ? " do not wind once, with two sides or more holding arcs, around a cycle of "
                                         : " are not 4 distinct indices in cyclic order into a cycle of ", n))
        return true;
    return false;
}

/// Pre: sizes agree.
bool check_block_ids(const Complex& c, Block b, Reporter& rep) {
    // an id in range that names a deleted cell
    auto dead = [&](const auto& x, const char* what, const auto&... where) {
        return !c.alive(x) && rep("dead.ref", "block ", b.v, ": ", where..., " names the deleted ", what, " ", x.v);
    };
    for (const HalfPatch hp : c.block_patches[b.v]) {
        if (hp.patch().v >= c.n_patches() && rep("block.patches", "block ", b.v, ": halfpatch ", hp.v, " of patch ",
                                                 hp.patch().v, " of ", c.n_patches()))
            return true;
        if (hp.patch().v < c.n_patches() && dead(hp.patch(), "patch", "block_patches")) return true;
    }
    const BlockFrame& f = c.block_frame[b.v];
    for (int k = 0; k < 8; ++k) {
        if (f.corner[k].v >= c.n_nodes() &&
            rep("block.corner", "block ", b.v, ": corner ", k, " is node ", f.corner[k].v, " of ", c.n_nodes()))
            return true;
        if (f.corner[k].v < c.n_nodes() && dead(f.corner[k], "node", "corner ", k)) return true;
    }
    for (int e = 0; e < 12; ++e) {
        for (const HalfArc h : f.edge_arcs[e]) {
            if (h.arc().v >= c.n_arcs() && rep("block.edge", "block ", b.v, ": edge ", e, " names arc ", h.arc().v))
                return true;
            if (h.arc().v < c.n_arcs() && dead(h.arc(), "arc", "edge ", e)) return true;
        }
        for (const Node n : f.edge_nodes[e]) {
            if (n.v >= c.n_nodes() && rep("block.edge", "block ", b.v, ": edge ", e, " names node ", n.v)) return true;
            if (n.v < c.n_nodes() && dead(n, "node", "edge ", e)) return true;
        }
    }
    for (int s = 0; s < 6; ++s) {
        const char* side = to_string(static_cast<Dir>(s));
        for (const Patch p : f.side_patches[s]) {
            if (p.v >= c.n_patches() && rep("block.side", "block ", b.v, ": side ", side, " names patch ", p.v))
                return true;
            if (p.v < c.n_patches() && dead(p, "patch", "side ", side)) return true;
        }
        for (const Arc a : f.side_arcs[s]) {
            if (a.v >= c.n_arcs() && rep("block.tiling", "block ", b.v, ": side ", side, " names arc ", a.v))
                return true;
            if (a.v < c.n_arcs() && dead(a, "arc", "side ", side)) return true;
        }
        for (const Node n : f.side_nodes[s]) {
            if (n.v >= c.n_nodes() && rep("block.tiling", "block ", b.v, ": side ", side, " names node ", n.v))
                return true;
            if (n.v < c.n_nodes() && dead(n, "node", "side ", side)) return true;
        }
    }
    return false;
}

/// Returns true when anything was found (the later phases would follow bad ids).
bool phase_ids(const Complex& c, bool degenerate, Reporter& rep) {
    const std::size_t before = rep.out.size();
    if (check_sizes(c, rep) || rep.out.size() > before) return true;
    if (check_arc_ids(c, rep)) return true;
    for (std::uint32_t p = 0; p < c.n_patches(); ++p)
        if (c.alive(Patch{p}) && check_patch_ids(c, Patch{p}, degenerate, rep)) return true;
    for (std::uint32_t b = 0; b < c.n_blocks(); ++b)
        if (c.alive(Block{b}) && check_block_ids(c, Block{b}, rep)) return true;
    return rep.out.size() > before;
}

// ---------------------------------------------------------------------------------------------------
// Phase 2: incidence and structure
// ---------------------------------------------------------------------------------------------------

bool check_cycles(const Complex& c, Reporter& rep) {
    for (std::uint32_t p = 0; p < c.n_patches(); ++p) {
        if (!c.alive(Patch{p})) continue;
        const auto& cyc = c.patch_arcs[p];
        for (std::size_t i = 0; i < cyc.size(); ++i) {
            const HalfArc h = cyc[i], g = cyc[(i + 1) % cyc.size()];
            if (c.halfarc_to(h) != c.halfarc_from(g) &&
                rep("patch.cycle", "patch ", p, ": ", name(h), " ends at node ", c.halfarc_to(h).v, " but the next, ",
                    name(g), ", starts at node ", c.halfarc_from(g).v))
                return true;
        }
    }
    return false;
}

/// block_patches against patch_block, both ways.
bool check_block_patches(const Complex& c, Reporter& rep) {
    std::vector<std::uint8_t> seen(2 * std::size_t{c.n_patches()}, 0);
    for (std::uint32_t b = 0; b < c.n_blocks(); ++b)
        for (const HalfPatch hp : c.block_patches[b]) {
            if (!c.alive(Block{b})) break;
            if (c.halfpatch_block(hp) != Block{b}) {
                const Block o = c.halfpatch_block(hp);
                if (rep("block.patches", "block ", b, " lists halfpatch ", hp.v, " (patch ", hp.patch().v, " side ",
                        hp.side(), "), which faces block ", o.valid() ? str(o.v) : "NONE"))
                    return true;
                continue;
            }
            if (seen[hp.v]++ && rep("block.patches", "block ", b, " lists halfpatch ", hp.v, " twice")) return true;
        }
    for (std::uint32_t p = 0; p < c.n_patches(); ++p)
        for (int j = 0; j < 2 && c.alive(Patch{p}); ++j) {
            const Block b = c.patch_block[p][j];
            if (b.valid() && !seen[2 * p + j] &&
                rep("block.patches", "patch ", p, " side ", j, " faces block ", b.v, ", which does not list halfpatch ",
                    2 * p + j))
                return true;
        }
    return false;
}

bool check_dirs(const Complex& c, Reporter& rep) {
    for (std::uint32_t p = 0; p < c.n_patches(); ++p) {
        if (!c.alive(Patch{p})) continue;
        const auto& d = c.patch_side_dir[p];
        for (int k = 0; k < 4; ++k) {
            const Dir a = d[k], b = d[(k + 1) % 4], o = d[(k + 2) % 4];
            if (!valid_dir(a)) {
                if (rep("patch.dirs", "patch ", p, ": side ", k, " has no direction")) return true;
            } else if (valid_dir(b) && axis(a) == axis(b)) {
                if (rep("patch.dirs", "patch ", p, ": sides ", k, " and ", (k + 1) % 4, " run ", to_string(a), " and ",
                        to_string(b), ", not perpendicular"))
                    return true;
            } else if (k < 2 && o != flip(a)) {
                if (rep("patch.dirs", "patch ", p, ": side ", k, " runs ", to_string(a), " but side ", k + 2, " runs ",
                        to_string(o), ", not ", to_string(flip(a))))
                    return true;
            }
        }
    }
    return false;
}

bool check_used(const Complex& c, Reporter& rep) {
    std::vector<bool> arc_used(c.n_arcs(), false), node_used(c.n_nodes(), false);
    for (std::uint32_t p = 0; p < c.n_patches(); ++p)
        for (const HalfArc h : c.patch_arcs[p])
            if (c.alive(Patch{p})) arc_used[h.arc().v] = true;
    for (std::uint32_t a = 0; a < c.n_arcs(); ++a) {
        if (!c.alive(Arc{a})) continue;
        if (!arc_used[a] && rep("arc.used", "arc ", a, " is on no patch")) return true;
        node_used[c.arc_node[a][0].v] = node_used[c.arc_node[a][1].v] = true;
    }
    for (std::uint32_t n = 0; n < c.n_nodes(); ++n)
        if (c.alive(Node{n}) && !node_used[n] && rep("node.used", "node ", n, " ends no arc")) return true;
    return false;
}

/// The derived upward incidence equals a recount from arc_node and patch_arcs.
bool check_upward(const Complex& c, Reporter& rep) {
    Complex fresh;
    fresh.arc_node = c.arc_node;
    fresh.patch_arcs = c.patch_arcs;
    fresh.node_flags = c.node_flags;
    fresh.arc_flags = c.arc_flags;
    fresh.patch_flags = c.patch_flags;
    fresh.rebuild_incidence();
    if (c.node_halfarcs.size() != c.n_nodes() || c.arc_patches.size() != c.n_arcs())
        return rep("incidence.up", "node_halfarcs has ", c.node_halfarcs.size(), " lists for ", c.n_nodes(),
                   " nodes, arc_patches ", c.arc_patches.size(), " for ", c.n_arcs(), " arcs");
    for (std::uint32_t n = 0; n < c.n_nodes(); ++n)
        if (sorted(c.node_halfarcs[n]) != sorted(fresh.node_halfarcs[n]))
            if (rep("incidence.up", "node ", n, ": node_halfarcs lists ", c.node_halfarcs[n].size(),
                    " halfarcs, the arcs end there ", fresh.node_halfarcs[n].size(), " times (or others)"))
                return true;
    for (std::uint32_t a = 0; a < c.n_arcs(); ++a)
        if (sorted(c.arc_patches[a]) != sorted(fresh.arc_patches[a]))
            if (rep("incidence.up", "arc ", a, ": arc_patches lists ", c.arc_patches[a].size(),
                    " patches, the cycles hold it ", fresh.arc_patches[a].size(), " times (or others)"))
                return true;
    return false;
}

/// Where an arc's direction in the current block came from.
struct DirSource {
    Dir dir = Dir::none;
    Patch patch;
    int side = -1;
};

/// The direction of every arc of block b's patches, in b's frame: one entry per arc (reset after use).
class BlockDirs {
public:
    /// `zero_free_dirs`: arcs of length 0 have no direction to agree on (degenerate mode: a pillow patch
    /// of two zero arcs collapses one onto the other although they run along different axes).
    BlockDirs(std::uint32_t n_arcs, const Complex* zero_free_dirs) : src_(n_arcs), zero_free_(zero_free_dirs) {}
    /// Fills the map for b; reports arc.dir for an arc two patches disagree on.
    bool build(const Complex& c, Block b, Reporter& rep) {
        for (const Arc a : touched_) src_[a.v] = {};
        touched_.clear();
        for (const HalfPatch hp : c.block_patches[b.v]) {
            if (c.halfpatch_block(hp) != b) continue;  // block.patches reported it
            const Patch p = hp.patch();
            for (int k = 0; k < 4; ++k) {
                const Dir d = in_frame(c, p, hp.side(), c.patch_side_dir[p.v][k]);
                if (!valid_dir(d)) continue;  // patch.dirs reported it
                for (const HalfArc h : c.patch_side(p, k))
                    if (add(b, h.arc(), h.reversed() ? flip(d) : d, p, k, rep)) return true;
            }
        }
        return false;
    }
    /// The direction of arc a's halfarc 0 in the block last built, or none if a is on none of its patches.
    [[nodiscard]] Dir dir(Arc a) const { return src_[a.v].dir; }

private:
    bool add(Block b, Arc a, Dir d, Patch p, int k, Reporter& rep) {
        DirSource& s = src_[a.v];
        if (s.dir == Dir::none) {
            s = {d, p, k};
            touched_.push_back(a);
            return false;
        }
        if (s.dir == d) return false;
        if (zero_free_ && zero_free_->arc_length[a.v] == 0) return false;
        return rep("arc.dir", "block ", b.v, ": arc ", a.v, " runs ", to_string(s.dir), " by patch ", s.patch.v,
                   " side ", s.side, " but ", to_string(d), " by patch ", p.v, " side ", k);
    }
    std::vector<DirSource> src_;
    std::vector<Arc> touched_;
    const Complex* zero_free_;
};

bool check_edges(const Complex& c, Block b, const BlockDirs& dirs, bool degenerate, Reporter& rep) {
    const BlockFrame& f = c.block_frame[b.v];
    for (int e = 0; e < 12; ++e) {
        const auto& run = f.edge_arcs[e];
        const Dir along = make_dir(edge_axes(e).axis, false);
        const Node lo = f.corner[edge_corner(e, false)], hi = f.corner[edge_corner(e, true)];
        if (run.empty()) {
            // collapsing: a block edge of length 0 whose arcs were collapsed joins its corners into one node
            if (degenerate && lo == hi && f.edge_nodes[e].empty()) continue;
            if (rep("block.edge", "block ", b.v, ": edge ", e, " has no arc")) return true;
            continue;
        }
        if (c.halfarc_from(run.front()) != lo &&
            rep("block.edge", "block ", b.v, ": edge ", e, " starts at node ", c.halfarc_from(run.front()).v,
                ", not at its corner ", edge_corner(e, false), " (node ", lo.v, ")"))
            return true;
        if (c.halfarc_to(run.back()) != hi &&
            rep("block.edge", "block ", b.v, ": edge ", e, " ends at node ", c.halfarc_to(run.back()).v,
                ", not at its corner ", edge_corner(e, true), " (node ", hi.v, ")"))
            return true;
        std::vector<Node> inner;
        for (std::size_t i = 0; i < run.size(); ++i) {
            const Dir d = dirs.dir(run[i].arc());
            const Dir hd = !valid_dir(d) ? d : run[i].reversed() ? flip(d) : d;
            const bool zero_len = degenerate && c.arc_length[run[i].arc().v] == 0;
            if (hd != along && !zero_len &&
                rep("block.edge", "block ", b.v, ": edge ", e, " ", name(run[i]), " runs ",
                    valid_dir(hd) ? to_string(hd) : "nowhere (on no patch of the block)", ", not ", to_string(along)))
                return true;
            if (i + 1 == run.size()) break;
            inner.push_back(c.halfarc_to(run[i]));
            if (c.halfarc_to(run[i]) != c.halfarc_from(run[i + 1]) &&
                rep("block.edge", "block ", b.v, ": edge ", e, " ", name(run[i]), " ends at node ",
                    c.halfarc_to(run[i]).v, " but the next starts at node ", c.halfarc_from(run[i + 1]).v))
                return true;
        }
        if (sorted(inner) != sorted(f.edge_nodes[e]) &&
            rep("block.edge", "block ", b.v, ": edge ", e, ": edge_nodes (", f.edge_nodes[e].size(),
                ") are not the run's ", inner.size(), " interior nodes"))
            return true;
    }
    return false;
}

/// Whether every arc has a length (the degenerate relaxations need the quantization).
[[nodiscard]] bool lengths_set(const Complex& c) {
    return c.arc_length.size() == c.n_arcs() &&
           std::none_of(c.arc_length.begin(), c.arc_length.end(), [](std::int32_t l) { return l == Complex::kUnset; });
}

/// The halfpatch of p on block b's side s: p faces b there and its outward normal is s. NONE if none.
[[nodiscard]] HalfPatch side_halfpatch(const Complex& c, Block b, int s, Patch p) {
    for (int j = 0; j < 2; ++j)
        if (c.patch_block[p.v][j] == b && outward_normal(c, p, j) == static_cast<Dir>(s)) return HalfPatch(p, j);
    return HalfPatch{};
}

/// Whether p has zero area under a complete quantization (a side sum of 0).
[[nodiscard]] bool zero_area(const Complex& c, Patch p) {
    for (int k = 0; k < 2; ++k)
        if (c.patch_side_length(p, k) == 0) return true;
    return false;
}

/// Whether side s of block b has zero area: an in-plane edge run sums to 0 (degenerate mode, lengths set).
[[nodiscard]] bool zero_side(const Complex& c, Block b, int s) {
    const int a = axis(static_cast<Dir>(s));
    for (const int e : {(a + 1) % 3, (a + 2) % 3}) {
        std::int64_t sum = 0;
        for (const HalfArc h : c.block_frame[b.v].edge_arcs[4 * e]) {
            if (c.arc_length[h.arc().v] < 0) return false;
            sum += c.arc_length[h.arc().v];
        }
        if (sum == 0) return true;
    }
    return false;
}

/// A halfpatch of p facing b, on any side: in a collapsing complex a zero-area patch's normal carries no
/// meaning (a block flat in two axes ends with its two patches on arbitrary sides).
[[nodiscard]] HalfPatch facing_halfpatch(const Complex& c, Block b, Patch p) {
    for (int j = 0; j < 2; ++j)
        if (c.patch_block[p.v][j] == b) return HalfPatch(p, j);
    return HalfPatch{};
}

/// `zero_ok`: degenerate mode with every length set (zero-area cells are recognisable).
bool check_sides(const Complex& c, Block b, bool degenerate, bool zero_ok, Reporter& rep) {
    const BlockFrame& f = c.block_frame[b.v];
    std::map<std::uint32_t, int> listed;  // halfpatch -> times listed on a matching side
    for (int s = 0; s < 6; ++s) {
        const char* side = to_string(static_cast<Dir>(s));
        // collapsing: a side of zero area loses its patches
        if (!degenerate && f.side_patches[s].empty() && rep("block.side", "block ", b.v, ": side ", side, " has no patch"))
            return true;
        for (const Patch p : f.side_patches[s]) {
            HalfPatch hp = side_halfpatch(c, b, s, p);
            if (hp.v == NONE && zero_ok && zero_area(c, p)) hp = facing_halfpatch(c, b, p);
            if (hp.v == NONE) {
                if (rep("block.side", "block ", b.v, ": side ", side, " lists patch ", p.v,
                        ", which does not face the block with outward normal ", side))
                    return true;
                continue;
            }
            ++listed[hp.v];
        }
    }
    for (const HalfPatch hp : c.block_patches[b.v]) {
        if (c.halfpatch_block(hp) != b) continue;
        const int n = listed.count(hp.v) ? listed[hp.v] : 0;
        if (n != 1) {
            const Dir d = outward_normal(c, hp.patch(), hp.side());
            if (rep("block.side", "block ", b.v, ": halfpatch ", hp.v, " (patch ", hp.patch().v, ", outward normal ",
                    to_string(d), ") is listed on ", n, " sides, not once"))
                return true;
        }
    }
    return false;
}

/// One side of one block: the boundary of the union of its patches must be its 4 edge runs.
/// Removes pairs of opposite halfarcs (an arc run both ways) from `hs`; returns whether any was removed.
bool cancel_opposite(std::vector<HalfArc>& hs) {
    bool any = false;
    for (std::size_t i = 0; i < hs.size(); ++i)
        for (std::size_t j = i + 1; j < hs.size(); ++j)
            if (hs[j] == hs[i].opp()) {
                hs.erase(hs.begin() + static_cast<std::ptrdiff_t>(j));
                hs.erase(hs.begin() + static_cast<std::ptrdiff_t>(i));
                any = true;
                --i;
                break;
            }
    return any;
}

bool check_tiling(const Complex& c, Block b, int s, bool degenerate, bool zero_ok, Reporter& rep) {
    const BlockFrame& f = c.block_frame[b.v];
    // collapsing: a side of zero area is being collapsed; what tiles it is not meaningful until it is gone
    if (zero_ok && zero_side(c, b, s)) return false;
    const Dir n = static_cast<Dir>(s);
    const char* side = to_string(n);
    std::map<std::uint32_t, std::array<int, 2>> uses;  // arc -> times used forward, backward (ordered: messages)
    std::vector<Node> nodes;
    for (const Patch p : f.side_patches[s]) {
        const HalfPatch hp = side_halfpatch(c, b, s, p);
        if (hp.v == NONE) continue;                     // block.side reported it
        for (const HalfArc h : c.halfpatch_arcs(hp)) {  // counter-clockwise about n
            ++uses[h.arc().v][h.reversed() ? 1 : 0];
            nodes.push_back(c.halfarc_from(h));
        }
    }
    std::vector<HalfArc> boundary;
    std::vector<Arc> interior;
    for (const auto& [a, u] : uses) {
        if (u[0] + u[1] == 1)
            boundary.emplace_back(Arc{a}, u[1] == 1);
        else if (u[0] == 1 && u[1] == 1)
            interior.push_back(Arc{a});
        else if (rep("block.tiling", "block ", b.v, ": side ", side, ": arc ", a, " is used ", u[0],
                     " times forward and ", u[1], " times backward by the side's patches (overlap)"))
            return true;
    }
    std::vector<HalfArc> edges = side_boundary(f, n);
    // collapsing: two edge runs of a side of zero width hold the same arcs both ways; they cancel, and the
    // side's interior lists are then not compared (they are rebuilt when the side is collapsed)
    const bool thin = degenerate && cancel_opposite(edges);
    const auto got = sorted_unique(boundary), want = sorted_unique(edges);
    if (got != want || want.size() != edges.size()) {
        std::vector<HalfArc> extra, missing;
        std::set_difference(got.begin(), got.end(), want.begin(), want.end(), std::back_inserter(extra));
        std::set_difference(want.begin(), want.end(), got.begin(), got.end(), std::back_inserter(missing));
        if (rep("block.tiling", "block ", b.v, ": side ", side,
                ": the boundary of its patches is not its 4 edge runs (",
                extra.empty() ? "" : str(name(extra.front()), " is extra"),
                !extra.empty() && !missing.empty() ? ", " : "",
                missing.empty() ? "" : str(name(missing.front()), " is missing"),
                extra.empty() && missing.empty() ? "an edge arc is repeated" : "", ")"))
            return true;
    }
    if (thin) return false;
    if (interior != sorted(f.side_arcs[s]) &&
        rep("block.tiling", "block ", b.v, ": side ", side, ": side_arcs (", f.side_arcs[s].size(), ") are not the ",
            interior.size(), " arcs inside the side"))
        return true;
    std::vector<Node> on_edges;
    for (const HalfArc h : edges) on_edges.push_back(c.halfarc_from(h));
    std::vector<Node> inside;
    const auto all_nodes = sorted_unique(nodes), edge_nodes = sorted_unique(on_edges);
    std::set_difference(all_nodes.begin(), all_nodes.end(), edge_nodes.begin(), edge_nodes.end(),
                        std::back_inserter(inside));
    if (inside != sorted(f.side_nodes[s]) &&
        rep("block.tiling", "block ", b.v, ": side ", side, ": side_nodes (", f.side_nodes[s].size(), ") are not the ",
            inside.size(), " nodes inside the side"))
        return true;
    return false;
}

bool phase_structure(const Complex& c, bool degenerate, Reporter& rep) {
    if (check_cycles(c, rep) || check_block_patches(c, rep) || check_dirs(c, rep) || check_used(c, rep) ||
        check_upward(c, rep))
        return true;
    // collapsing: zero arcs may carry two directions (only with a quantization to tell them)
    const bool lengths = degenerate && lengths_set(c);
    BlockDirs dirs(c.n_arcs(), lengths ? &c : nullptr);
    for (std::uint32_t i = 0; i < c.n_blocks(); ++i) {
        const Block b{i};
        if (!c.alive(b)) continue;
        if (dirs.build(c, b, rep) || check_edges(c, b, dirs, degenerate, rep) ||
            check_sides(c, b, degenerate, lengths, rep))
            return true;
        for (int s = 0; s < 6; ++s)
            if (check_tiling(c, b, s, degenerate, lengths, rep)) return true;
    }
    return false;
}

// ---------------------------------------------------------------------------------------------------
// Phases 3 and 4: the quantization
// ---------------------------------------------------------------------------------------------------

/// Sum of arc_length over a block edge run. Pre: every length is set.
[[nodiscard]] std::int64_t run_sum(const Complex& c, const std::vector<HalfArc>& run) {
    std::int64_t s = 0;
    for (const HalfArc h : run) s += c.arc_length[h.arc().v];
    return s;
}

/// Returns true to stop, and sets `usable` to whether every length is set and non-negative.
bool check_lengths(const Complex& c, Reporter& rep, bool& usable) {
    usable = true;
    for (std::uint32_t a = 0; a < c.n_arcs(); ++a) {
        if (!c.alive(Arc{a})) continue;
        const std::int32_t l = c.arc_length[a];
        if (l == Complex::kUnset) {
            usable = false;
            if (rep("quant.unset", "arc ", a, " has no length")) return true;
        } else if (l < 0) {
            usable = false;
            if (rep("quant.negative", "arc ", a, " has length ", l)) return true;
        }
    }
    return false;
}

bool check_patch_sums(const Complex& c, Reporter& rep) {
    for (std::uint32_t p = 0; p < c.n_patches(); ++p)
        for (int k = 0; k < 2 && c.alive(Patch{p}); ++k) {
            const std::int64_t x = c.patch_side_length(Patch{p}, k), y = c.patch_side_length(Patch{p}, k + 2);
            if (x != y && rep("quant.patch", "patch ", p, ": side ", k, " sum ", x, " != side ", k + 2, " sum ", y))
                return true;
        }
    return false;
}

/// In a T-mesh a block side is tiled by several patches, so "opposite sides of a block side agree" must
/// compare the block's edge runs (each possibly split into several arcs at T-nodes), never the sides of
/// one patch on it (a patch may span only part of the side). The condition: the 4 edge runs parallel to
/// each axis have equal sums. With quant.patch and a valid tiling it is implied (sum over a side's
/// patches of (side along +e) - (side along -e) = 0; every interior arc is run once each way and cancels,
/// leaving the two edge runs along e), so alone it fires only on a broken structure; it is still checked
/// on its own, because the block's grid size is read from these sums.
bool check_block_sums(const Complex& c, Reporter& rep) {
    for (std::uint32_t b = 0; b < c.n_blocks(); ++b) {
        if (!c.alive(Block{b})) continue;
        const BlockFrame& f = c.block_frame[b];
        for (int a = 0; a < 3; ++a) {
            const std::int64_t s0 = run_sum(c, f.edge_arcs[4 * a]);
            for (int k = 1; k < 4; ++k) {
                const std::int64_t s = run_sum(c, f.edge_arcs[4 * a + k]);
                if (s != s0 && rep("quant.block", "block ", b, " axis ", to_string(make_dir(a, false)), ": edge ",
                                   4 * a, " sum ", s0, " != edge ", 4 * a + k, " sum ", s))
                    return true;
            }
        }
    }
    return false;
}

/// Pre: every length is set and non-negative.
bool check_zeros(const Complex& c, Reporter& rep) {
    for (std::uint32_t a = 0; a < c.n_arcs(); ++a)
        if (c.alive(Arc{a}) && c.arc_length[a] == 0 && rep("zero.arc", "arc ", a, " has length 0")) return true;
    for (std::uint32_t p = 0; p < c.n_patches(); ++p)
        for (int k = 0; k < 4 && c.alive(Patch{p}); ++k)
            if (c.patch_side_length(Patch{p}, k) == 0) {
                if (rep("zero.patch", "patch ", p, ": side ", k, " sums to 0 (zero area)")) return true;
                break;
            }
    for (std::uint32_t b = 0; b < c.n_blocks(); ++b)
        for (int e = 0; e < 12 && c.alive(Block{b}); ++e)
            if (run_sum(c, c.block_frame[b].edge_arcs[e]) == 0) {
                if (rep("zero.block", "block ", b, ": edge ", e, " sums to 0 (zero volume)")) return true;
                break;
            }
    return false;
}

bool phase_quantization(const Complex& c, const TMeshCheckOptions& opt, Reporter& rep) {
    bool usable = false;
    if (check_lengths(c, rep, usable)) return true;
    if (!usable) return false;
    if (check_patch_sums(c, rep) || check_block_sums(c, rep)) return true;
    return opt.after_collapse && check_zeros(c, rep);
}

}  // namespace

std::span<const char* const> tmesh_rules() {
    return kRules;
}

std::vector<Violation> check_tmesh(const Complex& c, TMeshCheckOptions opt) {
    std::vector<Violation> out;
    Reporter rep{out, opt.all};
    if (phase_ids(c, opt.degenerate, rep)) return out;
    if (phase_structure(c, opt.degenerate, rep)) return out;
    if (opt.require_quantization || opt.after_collapse) phase_quantization(c, opt, rep);
    return out;
}

}  // namespace hexc
