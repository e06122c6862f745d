#include "collapse/connectivity.hpp"

#include <algorithm>
#include <array>
#include <unordered_map>

#include "collapse/frame_detail.hpp"
#include "core/str.hpp"

namespace hexc::collapse {

namespace {

template <class T>
void erase_value(std::vector<T>& xs, const T& x) {
    xs.erase(std::remove(xs.begin(), xs.end(), x), xs.end());
}

template <class T>
void sort_unique(std::vector<T>& xs) {
    std::sort(xs.begin(), xs.end());
    xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
}

template <class T>
bool contains(const std::vector<T>& xs, const T& x) {
    return std::find(xs.begin(), xs.end(), x) != xs.end();
}

/// Removes cycle entry i of patch p, keeping the side begins on the same arcs (a side that held only
/// that arc becomes empty).
void erase_cycle_entry(Complex& cx, Patch p, std::size_t i) {
    auto& cyc = cx.patch_arcs[p.v];
    cyc.erase(cyc.begin() + static_cast<std::ptrdiff_t>(i));
    const std::size_t n = cyc.size();
    for (auto& b : cx.patch_side_begin[p.v]) {
        if (b > i) --b;
        if (n > 0 && b >= n) b = 0;
    }
}

void replace_node(BlockFrame& f, Node from, Node to) {
    for (Node& n : f.corner)
        if (n == from) n = to;
    for (auto& en : f.edge_nodes)
        for (Node& n : en)
            if (n == from) n = to;
    for (auto& sn : f.side_nodes)
        for (Node& n : sn)
            if (n == from) n = to;
}

/// The halfarc of arc `to` with the same ends as halfarc h (of a parallel arc). Pre: the arcs join the
/// same two distinct nodes.
HalfArc same_ends(const Complex& cx, HalfArc h, Arc to) {
    return HalfArc(to, cx.arc_node[to.v][0] != cx.halfarc_from(h));
}

}  // namespace

namespace detail {

/// The blocks whose frames may name arc a or its nodes: the blocks of a's patches and of the patches
/// of every arc at a's end nodes. Sorted, unique, live.
std::vector<Block> blocks_around_nodes(const Complex& cx, std::initializer_list<Node> nodes) {
    std::vector<Block> out;
    for (const Node n : nodes)
        for (const HalfArc h : cx.node_halfarcs[n.v])
            for (const Patch p : cx.arc_patches[h.arc().v])
                for (const Block b : cx.patch_block[p.v])
                    if (b.valid()) out.push_back(b);
    sort_unique(out);
    return out;
}

/// Restores the frame's derived lists after cells were merged: T-nodes of an edge run that became its
/// corner leave edge_nodes, side nodes that are corners or on an edge leave side_nodes, side arcs that are
/// on an edge run leave side_arcs; every list loses repeats.
void normalize_frame(BlockFrame& f, const Complex& cx) {
    std::vector<Node> on_edges(f.corner.begin(), f.corner.end());
    std::vector<Arc> edge_arcs;
    for (int i = 0; i < 12; ++i) {
        auto& en = f.edge_nodes[i];
        // the corners of run i are its first arc's from-node and last arc's to-node
        if (!f.edge_arcs[i].empty()) {
            const Node lo = cx.halfarc_from(f.edge_arcs[i].front()), hi = cx.halfarc_to(f.edge_arcs[i].back());
            erase_value(en, lo);
            erase_value(en, hi);
        } else {
            en.clear();
        }
        sort_unique(en);
        on_edges.insert(on_edges.end(), en.begin(), en.end());
        for (const HalfArc h : f.edge_arcs[i]) edge_arcs.push_back(h.arc());
    }
    sort_unique(on_edges);
    sort_unique(edge_arcs);
    for (int s = 0; s < 6; ++s) {
        auto& sn = f.side_nodes[s];
        sort_unique(sn);
        sn.erase(std::remove_if(sn.begin(), sn.end(), [&](Node n) { return std::binary_search(on_edges.begin(), on_edges.end(), n); }),
                 sn.end());
        auto& sa = f.side_arcs[s];
        sort_unique(sa);
        sa.erase(std::remove_if(sa.begin(), sa.end(), [&](Arc a) { return std::binary_search(edge_arcs.begin(), edge_arcs.end(), a); }),
                 sa.end());
    }
}

}  // namespace detail

using detail::blocks_around_nodes;
using detail::normalize_frame;

// ---- arc collapse -----------------------------------------------------------------------------------

std::string can_collapse_arc(const Complex& cx, HalfArc h) {
    const Arc a = h.arc();
    if (!h.valid() || a.v >= cx.n_arcs() || !cx.alive(a)) return "not a live arc";
    const Node from = cx.halfarc_from(h), to = cx.halfarc_to(h);
    if (from == to) return str("arc ", a.v, " is a loop at node ", from.v);
    if (!cx.alive(from) || !cx.alive(to)) return str("arc ", a.v, " ends at a deleted node");
    for (const HalfArc g : cx.node_halfarcs[from.v])
        if (g.arc() != a && cx.halfarc_to(g) == to)
            return str("arc ", g.arc().v, " also joins nodes ", from.v, " and ", to.v, " (it would become a loop)");
    // a patch through both nodes that does not hold the arc would be pinched into a non-disk
    for (const HalfArc g : cx.node_halfarcs[from.v])
        for (const Patch q : cx.arc_patches[g.arc().v]) {
            bool has_arc = false, has_to = false;
            for (const HalfArc x : cx.patch_arcs[q.v]) {
                has_arc = has_arc || x.arc() == a;
                has_to = has_to || cx.halfarc_from(x) == to;
            }
            if (has_to && !has_arc)
                return str("patch ", q.v, " passes through nodes ", from.v, " and ", to.v, " without arc ", a.v,
                           " (it would be pinched)");
        }
    return "";
}

void collapse_arc_connectivity(Complex& cx, HalfArc h) {
    const Arc a = h.arc();
    const Node from = cx.halfarc_from(h), to = cx.halfarc_to(h);
    const std::vector<Block> blocks = blocks_around_nodes(cx, {from, to});
    // patch cycles lose the arc
    std::vector<Patch> patches = cx.arc_patches[a.v];
    sort_unique(patches);
    for (const Patch p : patches)
        for (std::size_t i = cx.patch_arcs[p.v].size(); i-- > 0;)
            if (cx.patch_arcs[p.v][i].arc() == a) erase_cycle_entry(cx, p, i);
    // arc ends at `from` move to `to`
    for (const HalfArc g : cx.node_halfarcs[from.v]) {
        if (g.arc() == a) continue;
        cx.arc_node[g.arc().v][g.reversed() ? 1 : 0] = to;
        cx.node_halfarcs[to.v].push_back(g);
    }
    erase_value(cx.node_halfarcs[to.v], h.opp());
    cx.node_halfarcs[from.v].clear();
    cx.arc_patches[a.v].clear();
    // frames
    for (const Block b : blocks) {
        BlockFrame& f = cx.block_frame[b.v];
        for (auto& run : f.edge_arcs)
            run.erase(std::remove_if(run.begin(), run.end(), [&](HalfArc x) { return x.arc() == a; }), run.end());
        for (auto& sa : f.side_arcs) erase_value(sa, a);
        replace_node(f, from, to);
        normalize_frame(f, cx);
    }
    cx.arc_flags[a.v] |= flag_dead;
    cx.node_flags[to.v] |= cx.node_flags[from.v] & (flag_boundary | flag_feature | flag_singular | flag_critical);
    cx.node_flags[from.v] |= flag_dead;
}

// ---- pillow-patch collapse --------------------------------------------------------------------------

namespace {

/// Why deleting interior patch p would cut the domain in two, or "": p's two blocks must stay joined by a
/// chain of blocks across other interior patches. Two floods from them, one block at a time each in turn,
/// stop when they meet or when one runs dry (then its blocks are the piece cut off): the cost is that of
/// the smaller side, or of the neighbourhood that joins them (usually the blocks around one arc).
std::string pinch_by_patch(const Complex& cx, Patch p) {
    if (cx.is_boundary(p)) return "";
    const std::array<Block, 2> ends = cx.patch_block[p.v];
    if (ends[0] == ends[1]) return "";
    std::unordered_map<std::uint32_t, int> side;  // block -> flood 0 or 1
    std::array<std::vector<Block>, 2> queue;
    std::array<std::size_t, 2> head{0, 0};
    for (int k = 0; k < 2; ++k) {
        side.emplace(ends[k].v, k);
        queue[k].push_back(ends[k]);
    }
    while (true) {
        for (int k = 0; k < 2; ++k) {
            if (head[k] == queue[k].size())
                return str("patch ", p.v, " is the last link between ", queue[k].size(), " block(s) around block ", ends[k].v,
                           " and the rest of the domain: without it they would touch it only along arcs (a pinch)");
            const Block b = queue[k][head[k]++];
            for (const HalfPatch hp : cx.block_patches[b.v]) {
                if (hp.patch() == p) continue;
                const Block c = cx.patch_block[hp.patch().v][1 - hp.side()];
                if (!c.valid()) continue;
                const auto [it, fresh] = side.emplace(c.v, k);
                if (fresh) queue[k].push_back(c);
                else if (it->second != k) return "";
            }
        }
    }
}

}  // namespace

std::string can_collapse_pillow_patch(const Complex& cx, Patch p, Arc moving) {
    if (!p.valid() || p.v >= cx.n_patches() || !cx.alive(p)) return "not a live patch";
    const auto& cyc = cx.patch_arcs[p.v];
    if (cyc.size() != 2) return str("patch ", p.v, " has ", cyc.size(), " arcs, a pillow patch has 2");
    if (cyc[0].arc() == cyc[1].arc()) return str("patch ", p.v, " is bounded by one arc twice");
    if (cyc[0].arc() != moving && cyc[1].arc() != moving) return str("arc ", moving.v, " does not bound patch ", p.v);
    if (cx.halfarc_from(cyc[0]) == cx.halfarc_to(cyc[0])) return str("patch ", p.v, " is bounded by loops");
    // another patch holding both arcs would hold the stationary one twice
    const Arc stay = cyc[0].arc() == moving ? cyc[1].arc() : cyc[0].arc();
    for (const Patch q : cx.arc_patches[moving.v]) {
        if (q == p) continue;
        for (const HalfArc x : cx.patch_arcs[q.v])
            if (x.arc() == stay) return str("patch ", q.v, " holds both arcs ", moving.v, " and ", stay.v, " of pillow patch ", p.v);
    }
    // an interior patch whose blocks nothing else joins: without it the domain would fall into two pieces
    // touching along arcs (a pinch no embedding can follow: the tets of one piece would be enclosed by
    // boundary faces); the patch waits until the piece has collapsed into it
    if (const std::string w = pinch_by_patch(cx, p); !w.empty()) return w;
    return "";
}

Arc pillow_partner(const Complex& cx, Patch p, Arc moving) {
    const auto& cyc = cx.patch_arcs[p.v];
    return cyc[0].arc() == moving ? cyc[1].arc() : cyc[0].arc();
}

void collapse_pillow_patch_connectivity(Complex& cx, Patch p, Arc moving) {
    const Arc stay = pillow_partner(cx, p, moving);
    std::vector<Block> blocks = blocks_around_nodes(cx, {cx.arc_node[moving.v][0], cx.arc_node[moving.v][1]});
    // p leaves its blocks
    for (int j = 0; j < 2; ++j) {
        const Block b = cx.patch_block[p.v][j];
        if (!b.valid()) continue;
        erase_value(cx.block_patches[b.v], HalfPatch(p, j));
        for (auto& sp : cx.block_frame[b.v].side_patches) erase_value(sp, p);
    }
    erase_value(cx.arc_patches[stay.v], p);
    // every other cycle with the moving arc takes the stationary one
    std::vector<Patch> patches = cx.arc_patches[moving.v];
    sort_unique(patches);
    for (const Patch q : patches) {
        if (q == p) continue;
        for (HalfArc& h : cx.patch_arcs[q.v])
            if (h.arc() == moving) {
                h = same_ends(cx, h, stay);
                cx.arc_patches[stay.v].push_back(q);
            }
    }
    for (const Block b : blocks) {
        BlockFrame& f = cx.block_frame[b.v];
        for (auto& run : f.edge_arcs)
            for (HalfArc& h : run)
                if (h.arc() == moving) h = same_ends(cx, h, stay);
        for (auto& sa : f.side_arcs)
            for (Arc& x : sa)
                if (x == moving) x = stay;
        normalize_frame(f, cx);
    }
    for (const Node n : cx.arc_node[moving.v])
        cx.node_halfarcs[n.v].erase(std::remove_if(cx.node_halfarcs[n.v].begin(), cx.node_halfarcs[n.v].end(),
                                                   [&](HalfArc h) { return h.arc() == moving; }),
                                    cx.node_halfarcs[n.v].end());
    cx.arc_patches[moving.v].clear();
    cx.arc_flags[stay.v] |= cx.arc_flags[moving.v] & (flag_boundary | flag_feature | flag_singular | flag_critical);
    cx.arc_flags[moving.v] |= flag_dead;
    cx.patch_flags[p.v] |= flag_dead;
    cx.patch_arcs[p.v].clear();
}

// ---- pillow-block collapse --------------------------------------------------------------------------

namespace {

/// The sorted arc set of patch p.
std::vector<Arc> arc_set(const Complex& cx, Patch p) {
    std::vector<Arc> out;
    for (const HalfArc h : cx.patch_arcs[p.v]) out.push_back(h.arc());
    sort_unique(out);
    return out;
}

/// The side of p facing b (0 or 1); -1 if none or both.
int side_facing(const Complex& cx, Patch p, Block b) {
    const auto& pb = cx.patch_block[p.v];
    if (pb[0] == b && pb[1] != b) return 0;
    if (pb[1] == b && pb[0] != b) return 1;
    return -1;
}

}  // namespace

std::string can_collapse_pillow_block(const Complex& cx, Block b, Patch vanishing) {
    if (!b.valid() || b.v >= cx.n_blocks() || !cx.alive(b)) return "not a live block";
    const auto& hps = cx.block_patches[b.v];
    if (hps.size() != 2) return str("block ", b.v, " has ", hps.size(), " halfpatches, a pillow block has 2");
    const Patch p1 = hps[0].patch(), p2 = hps[1].patch();
    if (p1 == p2) return str("block ", b.v, " sees patch ", p1.v, " from both sides");
    if (vanishing != p1 && vanishing != p2) return str("patch ", vanishing.v, " does not bound block ", b.v);
    if (arc_set(cx, p1) != arc_set(cx, p2)) return str("patches ", p1.v, " and ", p2.v, " of block ", b.v, " have different arcs");
    const int j1 = side_facing(cx, vanishing, b);
    if (j1 < 0) return str("patch ", vanishing.v, " does not face block ", b.v, " from one side");
    if (!cx.patch_block[vanishing.v][1 - j1].valid()) return str("patch ", vanishing.v, " is on the boundary (it must stay)");
    const Patch other = vanishing == p1 ? p2 : p1;
    if (side_facing(cx, other, b) < 0) return str("patch ", other.v, " does not face block ", b.v, " from one side");
    const int j2 = side_facing(cx, other, b);
    if (cx.patch_block[vanishing.v][1 - j1] == cx.patch_block[other.v][1 - j2] && cx.patch_block[vanishing.v][1 - j1].valid())
        return str("block ", b.v, " has the same block on both sides (the patch would bound one block twice)");
    // a closed block boundary of two disks runs every arc once each way; the other patch then faces the
    // block beyond with the orientation the vanishing one had
    std::vector<HalfArc> c1 = cx.halfpatch_arcs(HalfPatch(vanishing, j1)), c2 = cx.halfpatch_arcs(HalfPatch(other, j2));
    for (HalfArc& h : c1) h = h.opp();
    std::sort(c1.begin(), c1.end());
    std::sort(c2.begin(), c2.end());
    if (c1 != c2) return str("patches ", vanishing.v, " and ", other.v, " of block ", b.v, " do not close it (folded: same orientation)");
    return "";
}

Patch pillow_block_partner(const Complex& cx, Block b, Patch vanishing) {
    const auto& hps = cx.block_patches[b.v];
    return hps[0].patch() == vanishing ? hps[1].patch() : hps[0].patch();
}

void collapse_pillow_block_connectivity(Complex& cx, Block b, Patch vanishing) {
    const Patch stay = pillow_block_partner(cx, b, vanishing);
    const int j1 = side_facing(cx, vanishing, b), j2 = side_facing(cx, stay, b);
    const Block b1 = cx.patch_block[vanishing.v][1 - j1];
    // R1: b's frame -> b1's frame, across `vanishing`
    const RotId r1 = j1 == 0 ? cx.patch_rotation[vanishing.v] : rot_inverse(cx.patch_rotation[vanishing.v]);
    // where b1 listed `vanishing`, it lists `stay`
    for (HalfPatch& hp : cx.block_patches[b1.v])
        if (hp == HalfPatch(vanishing, 1 - j1)) hp = HalfPatch(stay, j2);
    for (auto& sp : cx.block_frame[b1.v].side_patches)
        for (Patch& q : sp)
            if (q == vanishing) q = stay;
    // `stay` faces b1 where it faced b; its side directions live in its block 0's frame
    cx.patch_block[stay.v][j2] = b1;
    const Block other = cx.patch_block[stay.v][1 - j2];
    if (j2 == 0) {
        for (Dir& d : cx.patch_side_dir[stay.v]) d = rotate(r1, d);
        // old rotation: b -> other; new: b1 -> other = (b -> other) after (b1 -> b)
        cx.patch_rotation[stay.v] = other.valid() ? rot_chain(rot_inverse(r1), cx.patch_rotation[stay.v]) : kRotIdentity;
    } else {
        // old rotation: other -> b; new: other -> b1
        cx.patch_rotation[stay.v] = rot_chain(cx.patch_rotation[stay.v], r1);
    }
    // a boundary patch keeps its block on side 0 (j2 == 1 means `other` is valid: side 0 is a block)
    for (const HalfArc h : cx.patch_arcs[vanishing.v]) erase_value(cx.arc_patches[h.arc().v], vanishing);
    cx.patch_arcs[vanishing.v].clear();
    cx.block_patches[b.v].clear();
    cx.block_frame[b.v] = BlockFrame{};
    cx.patch_flags[stay.v] |= cx.patch_flags[vanishing.v] & (flag_boundary | flag_feature | flag_singular | flag_critical);
    cx.patch_flags[vanishing.v] |= flag_dead;
    cx.block_flags[b.v] |= flag_dead;
}

// ---- cigar-block collapse ---------------------------------------------------------------------------

std::string can_collapse_cigar_block(const Complex& cx, Block b) {
    if (!b.valid() || b.v >= cx.n_blocks() || !cx.alive(b)) return "not a live block";
    const auto& hps = cx.block_patches[b.v];
    if (hps.size() != 1) return str("block ", b.v, " has ", hps.size(), " halfpatches, a cigar block has 1");
    const HalfPatch hp = hps[0];
    const Block c = cx.patch_block[hp.patch().v][1 - hp.side()];
    if (!c.valid()) return str("patch ", hp.patch().v, " of cigar block ", b.v, " is on the boundary");
    if (c == b) return str("block ", b.v, " sees its only patch ", hp.patch().v, " from both sides");
    return "";
}

CigarLeftovers cigar_leftovers(const Complex& cx, Block b) {
    CigarLeftovers out;
    const Patch p = cx.block_patches[b.v][0].patch();
    for (const HalfArc h : cx.patch_arcs[p.v]) {
        const auto& ps = cx.arc_patches[h.arc().v];
        if (std::all_of(ps.begin(), ps.end(), [&](Patch q) { return q == p; })) out.arcs.push_back(h.arc());
    }
    sort_unique(out.arcs);
    for (const Arc a : out.arcs)
        for (const Node n : cx.arc_node[a.v]) {
            const auto& hs = cx.node_halfarcs[n.v];
            if (std::all_of(hs.begin(), hs.end(), [&](HalfArc g) { return std::binary_search(out.arcs.begin(), out.arcs.end(), g.arc()); }))
                out.nodes.push_back(n);
        }
    sort_unique(out.nodes);
    return out;
}

void collapse_cigar_block_connectivity(Complex& cx, Block b) {
    const HalfPatch hp = cx.block_patches[b.v][0];
    const Patch p = hp.patch();
    const Block c = cx.patch_block[p.v][1 - hp.side()];
    const CigarLeftovers left = cigar_leftovers(cx, b);
    erase_value(cx.block_patches[c.v], hp.opp());
    BlockFrame& f = cx.block_frame[c.v];
    for (auto& sp : f.side_patches) erase_value(sp, p);
    std::vector<Arc> still;  // arcs of c's remaining patches
    for (const HalfPatch x : cx.block_patches[c.v])
        for (const HalfArc h : cx.patch_arcs[x.patch().v]) still.push_back(h.arc());
    sort_unique(still);
    for (auto& sa : f.side_arcs)
        sa.erase(std::remove_if(sa.begin(), sa.end(), [&](Arc a) { return !std::binary_search(still.begin(), still.end(), a); }), sa.end());
    for (const HalfArc h : cx.patch_arcs[p.v]) erase_value(cx.arc_patches[h.arc().v], p);
    for (const Arc a : left.arcs) {
        for (const Node n : cx.arc_node[a.v])
            cx.node_halfarcs[n.v].erase(std::remove_if(cx.node_halfarcs[n.v].begin(), cx.node_halfarcs[n.v].end(),
                                                       [&](HalfArc g) { return g.arc() == a; }),
                                        cx.node_halfarcs[n.v].end());
        cx.arc_flags[a.v] |= flag_dead;
    }
    for (const Node n : left.nodes) {
        for (auto& sn : f.side_nodes) erase_value(sn, n);
        cx.node_flags[n.v] |= flag_dead;
    }
    cx.patch_arcs[p.v].clear();
    cx.patch_flags[p.v] |= flag_dead;
    cx.block_patches[b.v].clear();
    cx.block_frame[b.v] = BlockFrame{};
    cx.block_flags[b.v] |= flag_dead;
}

// ---- compaction -------------------------------------------------------------------------------------

namespace {

template <class Id>
std::vector<std::uint32_t> live_map(const Complex& cx, std::uint32_t n) {
    std::vector<std::uint32_t> map(n, NONE);
    std::uint32_t next = 0;
    for (std::uint32_t i = 0; i < n; ++i)
        if (cx.alive(Id{i})) map[i] = next++;
    return map;
}

template <class T>
void compact_vec(std::vector<T>& xs, const std::vector<std::uint32_t>& map) {
    std::size_t k = 0;
    for (std::size_t i = 0; i < xs.size() && i < map.size(); ++i)
        if (map[i] != NONE) {
            if (k != i) xs[k] = std::move(xs[i]);  // never self-move: a moved-from vector is empty
            ++k;
        }
    xs.resize(k);
}

}  // namespace

CellMaps compact_complex(Complex& cx, Embedding* embp, const TetMesh* mp) {
    CellMaps cm;
    cm.node = live_map<Node>(cx, cx.n_nodes());
    cm.arc = live_map<Arc>(cx, cx.n_arcs());
    cm.patch = live_map<Patch>(cx, cx.n_patches());
    cm.block = live_map<Block>(cx, cx.n_blocks());
    // anchors of the live cells, in new order
    std::vector<Vert> node_vert;
    std::vector<std::pair<Edge, Edge>> arc_ends;
    std::vector<HalfFace> patch_anchor;
    std::vector<Tet> block_anchor;
    if (embp) {
        const Embedding& emb = *embp;
        for (std::uint32_t i = 0; i < cx.n_nodes(); ++i)
            if (cm.node[i] != NONE) node_vert.push_back(emb.node_vert(Node{i}));
        for (std::uint32_t i = 0; i < cx.n_arcs(); ++i)
            if (cm.arc[i] != NONE) arc_ends.emplace_back(emb.arc_first(Arc{i}), emb.arc_last(Arc{i}));
        for (std::uint32_t i = 0; i < cx.n_patches(); ++i)
            if (cm.patch[i] != NONE) patch_anchor.push_back(emb.patch_anchor(Patch{i}));
        for (std::uint32_t i = 0; i < cx.n_blocks(); ++i)
            if (cm.block[i] != NONE) block_anchor.push_back(emb.block_anchor(Block{i}));
    }
    // the complex's references
    auto nmap = [&](Node& n) { if (n.valid()) n = Node{cm.node[n.v]}; };
    auto amap = [&](HalfArc& h) { if (h.valid()) h = HalfArc(Arc{cm.arc[h.arc().v]}, h.reversed()); };
    auto pmap = [&](Patch& p) { if (p.valid()) p = Patch{cm.patch[p.v]}; };
    auto bmap = [&](Block& b) { if (b.valid()) b = Block{cm.block[b.v]}; };
    for (auto& ends : cx.arc_node)
        for (Node& n : ends) nmap(n);
    for (auto& cyc : cx.patch_arcs)
        for (HalfArc& h : cyc) amap(h);
    for (auto& pb : cx.patch_block)
        for (Block& b : pb) bmap(b);
    for (auto& hps : cx.block_patches)
        for (HalfPatch& hp : hps) hp = HalfPatch(Patch{cm.patch[hp.patch().v]}, hp.side());
    for (BlockFrame& f : cx.block_frame) {
        for (Node& n : f.corner) nmap(n);
        for (auto& run : f.edge_arcs)
            for (HalfArc& h : run) amap(h);
        for (auto& sp : f.side_patches)
            for (Patch& p : sp) pmap(p);
        for (auto& sa : f.side_arcs)
            for (Arc& a : sa) a = Arc{cm.arc[a.v]};
        for (auto& sn : f.side_nodes)
            for (Node& n : sn) nmap(n);
        for (auto& en : f.edge_nodes)
            for (Node& n : en) nmap(n);
    }
    compact_vec(cx.node_flags, cm.node);
    compact_vec(cx.arc_node, cm.arc);
    compact_vec(cx.arc_flags, cm.arc);
    compact_vec(cx.arc_length, cm.arc);
    compact_vec(cx.arc_param_length, cm.arc);
    compact_vec(cx.patch_arcs, cm.patch);
    compact_vec(cx.patch_block, cm.patch);
    compact_vec(cx.patch_side_begin, cm.patch);
    compact_vec(cx.patch_side_dir, cm.patch);
    compact_vec(cx.patch_flags, cm.patch);
    compact_vec(cx.patch_rotation, cm.patch);
    compact_vec(cx.block_patches, cm.block);
    compact_vec(cx.block_frame, cm.block);
    compact_vec(cx.block_flags, cm.block);
    cx.rebuild_incidence();
    if (!embp) return cm;
    const TetMesh& m = *mp;
    Embedding& memb = *embp;
    // the embedding's tags
    TagChannels& tg = memb.tags();
    for (std::uint32_t t = 0; t < m.tet_capacity(); ++t) {
        if (tg.tet[t] != NONE) tg.tet[t] = cm.block[tg.tet[t]];
        for (int lf = 0; lf < 4; ++lf) {
            std::uint32_t& x = tg.hf[4 * t + lf];
            if (x != NONE) x = 2 * cm.patch[x >> 1] + (x & 1u);
        }
    }
    for (std::uint32_t e = 0; e < m.edge_capacity(); ++e)
        if (tg.edge[e] != NONE) tg.edge[e] = cm.arc[tg.edge[e]];
    for (std::uint32_t v = 0; v < m.vert_capacity(); ++v)
        if (tg.vert[v] != NONE) tg.vert[v] = cm.node[tg.vert[v]];
    memb.fit_cells();
    for (std::uint32_t i = 0; i < node_vert.size(); ++i) memb.set_node_vert(Node{i}, node_vert[i]);
    for (std::uint32_t i = 0; i < arc_ends.size(); ++i) memb.set_arc_ends(Arc{i}, arc_ends[i].first, arc_ends[i].second);
    for (std::uint32_t i = 0; i < patch_anchor.size(); ++i) memb.set_patch_anchor(Patch{i}, patch_anchor[i]);
    for (std::uint32_t i = 0; i < block_anchor.size(); ++i) memb.set_block_anchor(Block{i}, block_anchor[i]);
    return cm;
}

}  // namespace hexc::collapse
