#include "collapse/bisect.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <queue>
#include <unordered_map>

#include "collapse/frame_detail.hpp"
#include "core/local.hpp"
#include "core/str.hpp"
#include "mesh/ops.hpp"

namespace hexc::collapse {

namespace {

[[nodiscard]] int side_mod(int k) {
    return ((k % 4) + 4) % 4;
}

/// The non-empty side pair of p as the lower side index (0 or 1), or -1 unless exactly the two sides
/// k and k+2 hold arcs.
int nonempty_pair(const Complex& cx, Patch p) {
    std::array<std::size_t, 4> n{};
    for (int k = 0; k < 4; ++k) n[k] = cx.patch_side_size(p, k);
    for (int k = 0; k < 2; ++k)
        if (n[k] > 0 && n[k + 2] > 0 && n[k + 1] == 0 && n[(k + 3) % 4] == 0) return k;
    return -1;
}

/// Inserts, after the split of arc a into a (from its node 0) and `piece` (to its node 1), the piece
/// next to every occurrence of a in the sequence, keeping it a head-to-tail chain. When `begins` is
/// given (a patch cycle), side begins keep naming the same arcs: every begin after an occurrence moves
/// one up.
void insert_piece(std::vector<HalfArc>& seq, Arc a, Arc piece, std::array<std::uint8_t, 4>* begins) {
    for (std::size_t i = seq.size(); i-- > 0;) {
        if (seq[i].arc() != a) continue;
        const bool rev = seq[i].reversed();
        // forward: a then piece; reversed: piece^-1 then a^-1 (the reversed piece takes slot i)
        seq.insert(seq.begin() + static_cast<std::ptrdiff_t>(rev ? i : i + 1), HalfArc(piece, rev));
        if (begins)
            for (auto& b : *begins)
                if (b > i) ++b;
    }
}

template <class T>
bool contains(const std::vector<T>& xs, const T& x) {
    return std::find(xs.begin(), xs.end(), x) != xs.end();
}

/// The result of the connectivity part, for the embedding part.
struct Bisected {
    std::array<ArcSplit, 2> split;  ///< per cut end (0: side k, 1: side k+2); invalid node: not split
    Arc c;
    Patch q;
};

/// Pre: can_cut_patch(cx, pc.p, pc.side, pc.d) is "" and the arcs pc asks to split were split (sp).
/// Adds c from X (side k) to Y (side k+2); q takes the half at corner N0 (the start of side k):
///     q = S_k[..X], c, S_k+2[Y..], S_k+3        p = S_k[X..], S_k+1, S_k+2[..Y], c^-1
Bisected split_patch_connectivity(Complex& cx, const PatchCut& pc, const std::array<ArcSplit, 2>& sp,
                                  double c_param_length) {
    const Patch p = pc.p;
    const int k = pc.side;
    std::array<std::vector<HalfArc>, 4> s;
    for (int j = 0; j < 4; ++j) s[j] = cx.patch_side(p, side_mod(k + j));
    const Node nx = sp[0].node.valid() ? sp[0].node : pc.node[0];
    const Node ny = sp[1].node.valid() ? sp[1].node : pc.node[1];
    std::size_t ix = 0, iy = 0;  // S_k[0..ix) reaches X; S_k+2[iy..) leaves Y
    while (ix < s[0].size() && cx.halfarc_from(s[0][ix]) != nx) ++ix;
    while (iy < s[2].size() && cx.halfarc_from(s[2][iy]) != ny) ++iy;
    std::int32_t c_length = 0;
    for (const HalfArc h : s[3]) c_length += cx.arc_length[h.arc().v];
    const std::uint8_t pflags = cx.patch_flags[p.v] & static_cast<std::uint8_t>(~flag_dead);
    const Arc c = cx.add_arc(nx, ny, pflags & flag_boundary);
    cx.arc_length[c.v] = c_length;
    cx.arc_param_length[c.v] = c_param_length;
    const auto cat = [](std::vector<HalfArc>& out, const std::vector<HalfArc>& v, std::size_t b, std::size_t e) {
        out.insert(out.end(), v.begin() + static_cast<std::ptrdiff_t>(b), v.begin() + static_cast<std::ptrdiff_t>(e));
    };
    // sides in order k, k+1, k+2, k+3 of each half; begins relative to side k at index 0
    std::vector<HalfArc> rest, qc;
    std::array<std::uint8_t, 4> pb{}, qb{};
    pb[0] = 0;
    cat(rest, s[0], ix, s[0].size());
    pb[1] = static_cast<std::uint8_t>(rest.size());
    cat(rest, s[1], 0, s[1].size());
    pb[2] = static_cast<std::uint8_t>(rest.size());
    cat(rest, s[2], 0, iy);
    pb[3] = static_cast<std::uint8_t>(rest.size());
    rest.push_back(HalfArc(c, true));
    qb[0] = 0;
    cat(qc, s[0], 0, ix);
    qb[1] = static_cast<std::uint8_t>(qc.size());
    qc.push_back(HalfArc(c, false));
    qb[2] = static_cast<std::uint8_t>(qc.size());
    cat(qc, s[2], iy, s[2].size());
    qb[3] = static_cast<std::uint8_t>(qc.size());
    cat(qc, s[3], 0, s[3].size());
    for (std::uint8_t& b : qb) b = static_cast<std::uint8_t>(b % qc.size());
    for (const HalfArc h : cx.patch_arcs[p.v]) std::erase(cx.arc_patches[h.arc().v], p);
    cx.patch_arcs[p.v] = std::move(rest);
    for (const HalfArc h : cx.patch_arcs[p.v]) cx.arc_patches[h.arc().v].push_back(p);
    for (int j = 0; j < 4; ++j) cx.patch_side_begin[p.v][side_mod(k + j)] = pb[j];
    const std::array<Block, 2> blocks = cx.patch_block[p.v];
    const Patch q = cx.add_patch(std::move(qc), blocks[0], blocks[1], pflags);
    for (int j = 0; j < 4; ++j) cx.patch_side_begin[q.v][side_mod(k + j)] = qb[j];
    cx.patch_side_dir[q.v] = cx.patch_side_dir[p.v];
    cx.patch_rotation[q.v] = cx.patch_rotation[p.v];
    // frames: q faces p's blocks from the same sides and lies on the same block side; c is a T-arc there
    for (int j = 0; j < 2; ++j)
        if (blocks[j].valid()) cx.block_patches[blocks[j].v].push_back(HalfPatch(q, j));
    for (int j = 0; j < 2; ++j) {
        const Block b = blocks[j];
        if (!b.valid() || (j == 1 && b == blocks[0])) continue;
        BlockFrame& f = cx.block_frame[b.v];
        for (int sd = 0; sd < 6; ++sd)
            if (contains(f.side_patches[sd], p) && !contains(f.side_patches[sd], q)) {
                f.side_patches[sd].push_back(q);
                f.side_arcs[sd].push_back(c);
            }
        detail::normalize_frame(f, cx);
    }
    return {sp, c, q};
}

// ---- the embedding part -------------------------------------------------------------------------

/// Parametric length of e, in the chart of a tet that contains it (the charts of the tets around an edge
/// differ by transitions, rigid maps, so any of them gives the same length).
double edge_length(const TetMesh& m, Edge e) {
    const Tet t = tet_of(m.edge_hf[e.v]);
    const Vec3* uvw = &m.tet_uvw[4 * t.v];
    return (uvw[m.local_vert(t, m.edge_v(e, 1))] - uvw[m.local_vert(t, m.edge_v(e, 0))]).norm();
}

std::array<Edge, 3> face_edges(const TetMesh& m, HalfFace h) {
    const auto& fe = local::face_edge[lf_of(h)];
    const Tet t = tet_of(h);
    return {m.edge(t, fe[0]), m.edge(t, fe[1]), m.edge(t, fe[2])};
}

/// Whether v is on p's boundary (or any cell's boundary of dimension < 2): on an arc or a node.
bool on_rim(const Embedding& emb, Vert v) {
    return emb.on_arc(v) || emb.node_of(v).valid();
}

/// The vertex of the arc path where the split node goes (index into verts, 1..n-1), after splitting a
/// single-edge arc. `fraction`: of the arc's length from arc_node[a][0]. Returns "" or why not.
std::string place_split_vertex(TetMesh& m, Embedding& emb, Arc a, double fraction, ShiftStats& st, Vert& out,
                               double& out_fraction) {
    std::vector<Edge> edges;
    std::vector<Vert> verts;
    if (!emb.arc_path(m, a, edges, verts) || edges.empty()) return str("arc ", a.v, " has a broken path");
    if (edges.size() == 1) {
        const double f = std::clamp(fraction, 0.1, 0.9);
        const Edge e = edges[0];
        const double s = m.edge_v(e, 0) == verts[0] ? f : 1.0 - f;
        const SplitEdgeResult r = split_edge(m, e, s);
        if (!r.ok()) return str("splitting the only edge of arc ", a.v, " failed: ", to_string(r.why));
        ++st.edge_splits;
        out = r.v;
        out_fraction = f;
        return "";
    }
    std::vector<double> cum{0.0};
    for (const Edge e : edges) cum.push_back(cum.back() + edge_length(m, e));
    const double target = fraction * cum.back();
    std::size_t best = 1;
    for (std::size_t i = 2; i < verts.size() - 1; ++i)
        if (std::abs(cum[i] - target) < std::abs(cum[best] - target)) best = i;
    out = verts[best];
    out_fraction = cum.back() > 0 ? cum[best] / cum.back() : 0.5;
    return "";
}

/// Dijkstra (parametric lengths) from `from` to `to` over the edges of faces hfs (side-0 half-faces of one
/// patch) that are in no arc, through vertices off every arc and node. Returns the edges in order from
/// `from`, empty if there is no such path.
std::vector<Edge> interior_path(const TetMesh& m, const Embedding& emb, const std::vector<HalfFace>& hfs, Vert from,
                                Vert to) {
    struct Step {
        std::uint32_t u, w, e;
        auto operator<=>(const Step&) const = default;
    };
    std::vector<Step> adj;
    for (const HalfFace h : hfs)
        for (const Edge e : face_edges(m, h)) {
            if (emb.arc_of(e).valid()) continue;
            const Vert a = m.edge_v(e, 0), b = m.edge_v(e, 1);
            adj.push_back({a.v, b.v, e.v});
            adj.push_back({b.v, a.v, e.v});
        }
    std::sort(adj.begin(), adj.end());
    adj.erase(std::unique(adj.begin(), adj.end()), adj.end());
    std::unordered_map<std::uint32_t, std::pair<double, std::uint32_t>> best;  // vertex -> (dist, edge in)
    using QE = std::pair<double, std::uint32_t>;
    std::priority_queue<QE, std::vector<QE>, std::greater<>> pq;
    best[from.v] = {0.0, NONE};
    pq.push({0.0, from.v});
    while (!pq.empty()) {
        const auto [d, u] = pq.top();
        pq.pop();
        if (d > best[u].first) continue;
        if (u == to.v) break;
        // the path touches p's rim only at its two ends
        if (u != from.v && on_rim(emb, Vert{u})) continue;
        auto it = std::lower_bound(adj.begin(), adj.end(), Step{u, 0, 0});
        for (; it != adj.end() && it->u == u; ++it) {
            const Vert w{it->w};
            if (w != to && on_rim(emb, w)) continue;
            const double nd = d + edge_length(m, Edge{it->e});
            const auto f = best.find(it->w);
            if (f != best.end() && f->second.first <= nd) continue;
            best[it->w] = {nd, it->e};
            pq.push({nd, it->w});
        }
    }
    std::vector<Edge> path;
    if (!best.contains(to.v)) return path;
    for (Vert v = to; v != from;) {
        const Edge e{best[v.v].second};
        path.push_back(e);
        v = m.edge_v(e, 0) == v ? m.edge_v(e, 1) : m.edge_v(e, 0);
    }
    std::reverse(path.begin(), path.end());
    return path;
}

/// Refines patch p so that an interior path can exist: edges of p in no arc whose two vertices are on
/// the rim (chords) are split at the middle; faces of p whose three edges are arc edges are split 1:3.
/// Returns "" or why a split failed; `did` tells whether anything was split.
std::string refine_patch_interior(TetMesh& m, Embedding& emb, Patch p, ShiftStats& st, DirtyVerts& dirty, bool& did) {
    did = false;
    std::vector<HalfFace> hfs;
    emb.patch_halffaces(m, p, hfs);
    std::vector<Edge> chords;
    for (const HalfFace h : hfs)
        for (const Edge e : face_edges(m, h))
            if (!emb.arc_of(e).valid() && on_rim(emb, m.edge_v(e, 0)) && on_rim(emb, m.edge_v(e, 1)))
                chords.push_back(e);
    did = !chords.empty();
    if (std::string w = detail::split_edges_at_middle(m, std::move(chords), st, dirty, str("a chord of patch ", p.v));
        !w.empty())
        return w;
    emb.patch_halffaces(m, p, hfs);
    for (const HalfFace h : hfs) {
        const auto es = face_edges(m, h);
        if (!std::all_of(es.begin(), es.end(), [&](Edge e) { return emb.arc_of(e).valid(); })) continue;
        const SplitFaceResult r = split_face(m, h, Eigen::Vector3d(1.0 / 3, 1.0 / 3, 1.0 / 3));
        if (!r.ok()) return str("splitting a face of patch ", p.v, " failed: ", to_string(r.why));
        ++st.face_splits;
        dirty.push_back(r.v);
        did = true;
    }
    return "";
}

/// The path of the new arc between the vertices of its two nodes through p's interior, refining p until
/// one exists (at most a few rounds: after one round every rim vertex has an interior neighbour).
std::string route_new_arc(TetMesh& m, Embedding& emb, Patch p, Vert from, Vert to, ShiftStats& st, DirtyVerts& dirty,
                          std::vector<Edge>& path) {
    std::vector<HalfFace> hfs;
    for (int round = 0; round < 4; ++round) {
        emb.patch_halffaces(m, p, hfs);
        path = interior_path(m, emb, hfs, from, to);
        if (!path.empty()) return "";
        bool did = false;
        const std::string why = refine_patch_interior(m, emb, p, st, dirty, did);
        if (!why.empty()) return why;
        if (!did) break;
    }
    return str("no path through the interior of patch ", p.v, " joins vertices ", from.v, " and ", to.v,
               " after refinement");
}

/// Moves the embedding onto the bisected complex. Pre: the connectivity was cut (b); per cut end that was
/// split, vx[e] is the new node's vertex and beyond[e] the split arc's edges from vx[e] to its old node 1;
/// path the new arc's edges; seed a side-0 half-face of p on q's side of the path; hfs0 p's side-0
/// half-faces before the cut.
void embed_bisection(const TetMesh& m, Embedding& emb, const Bisected& b, Patch p, const std::array<Vert, 2>& vx,
                     const std::array<std::vector<Edge>, 2>& beyond, const std::vector<Edge>& path, HalfFace seed,
                     const std::vector<HalfFace>& hfs0, const std::array<Arc, 2>& split_arc) {
    emb.fit_cells();
    for (int e = 0; e < 2; ++e) {
        if (!b.split[e].node.valid()) continue;
        for (const Edge x : beyond[e]) emb.assign_edge(m, x, b.split[e].piece);
        emb.set_node(vx[e], b.split[e].node);
        emb.set_node_vert(b.split[e].node, vx[e]);
        emb.refresh_arc_ends(m, split_arc[e]);
        emb.refresh_arc_ends(m, b.split[e].piece);
    }
    for (const Edge e : path) emb.assign_edge(m, e, b.c);
    emb.refresh_arc_ends(m, b.c);
    // q takes the faces on its side of c: patch_halffaces floods from the anchor up to arc edges
    const HalfFace p_anchor = emb.patch_anchor(p);
    emb.set_patch_anchor(p, seed);
    std::vector<HalfFace> region;
    emb.patch_halffaces(m, p, region);
    for (const HalfFace h : region) emb.assign_face(m, h, HalfPatch(b.q, 0));
    emb.set_patch_anchor(b.q, seed);
    // p's anchor: the old one if it stayed in p, else any face of p from before that did
    HalfFace keep = p_anchor;
    if (emb.patch_of(keep) != p)
        for (const HalfFace h : hfs0)
            if (emb.patch_of(h) == p) keep = h;
    emb.set_patch_anchor(p, keep);
}

/// The side-0 half-face of hfs whose face has edge e (invalid if none).
HalfFace face_at_edge(const TetMesh& m, const std::vector<HalfFace>& hfs, Edge e) {
    for (const HalfFace h : hfs) {
        const auto es = face_edges(m, h);
        if (std::find(es.begin(), es.end(), e) != es.end()) return h;
    }
    return {};
}

}  // namespace

// ---- checks and plan ----------------------------------------------------------------------------------

std::string can_cut_patch(const Complex& cx, Patch p, int k, std::int32_t d) {
    if (!p.valid() || p.v >= cx.n_patches() || !cx.alive(p)) return "not a live patch";
    if (k < 0 || k > 3) return str("patch ", p.v, ": no side ", k);
    std::vector<Arc> arcs;
    for (const HalfArc h : cx.patch_arcs[p.v]) {
        const Arc a = h.arc();
        if (cx.arc_length[a.v] == Complex::kUnset) return str("arc ", a.v, " of patch ", p.v, " has no length");
        if (cx.arc_node[a.v][0] == cx.arc_node[a.v][1]) return str("arc ", a.v, " of patch ", p.v, " is a loop");
        arcs.push_back(a);
    }
    std::sort(arcs.begin(), arcs.end());
    if (std::adjacent_find(arcs.begin(), arcs.end()) != arcs.end())
        return str("patch ", p.v, " holds an arc twice (self-adjacent): not supported");
    for (const int j : {k, side_mod(k + 2)})
        for (const HalfArc h : cx.patch_side(p, j))
            if (cx.arc_length[h.arc().v] == 0)
                return str("patch ", p.v, " has the zero arc ", h.arc().v, " on side ", j,
                           ": the bisection is not executable");
    const std::int64_t len = cx.patch_side_length(p, k);
    if (d <= 0 || d >= len) return str("patch ", p.v, ": distance ", d, " is not inside side ", k, " (length ", len, ")");
    const PatchCut pc = plan_patch_cut(cx, p, k, d);
    if (!pc.split[0] && !pc.split[1] && pc.node[0] == pc.node[1])
        return str("patch ", p.v, ": the new arc would be a loop at node ", pc.node[0].v);
    return "";
}

PatchCut plan_patch_cut(const Complex& cx, Patch p, int k, std::int32_t d) {
    PatchCut pc;
    pc.p = p;
    pc.side = k;
    pc.d = d;
    // X: along side k from its start
    std::int32_t acc = 0;
    for (const HalfArc h : cx.patch_side(p, k)) {
        const std::int32_t l = cx.arc_length[h.arc().v];
        if (acc + l >= d) {
            pc.at[0] = h;
            pc.split[0] = acc + l > d;
            const std::int32_t r = d - acc;  // from the halfarc's from-end
            pc.first_length[0] = h.reversed() ? l - r : r;
            if (!pc.split[0]) pc.node[0] = cx.halfarc_to(h);
            break;
        }
        acc += l;
    }
    // Y: along side k+2 back from its end
    const std::vector<HalfArc> s2 = cx.patch_side(p, side_mod(k + 2));
    acc = 0;
    for (auto it = s2.rbegin(); it != s2.rend(); ++it) {
        const HalfArc h = *it;
        const std::int32_t l = cx.arc_length[h.arc().v];
        if (acc + l >= d) {
            pc.at[1] = h;
            pc.split[1] = acc + l > d;
            const std::int32_t r = l - (d - acc);  // from the halfarc's from-end
            pc.first_length[1] = h.reversed() ? l - r : r;
            if (!pc.split[1]) pc.node[1] = cx.halfarc_from(h);
            break;
        }
        acc += l;
    }
    return pc;
}

std::string can_bisect_patch(const Complex& cx, Patch p) {
    if (!p.valid() || p.v >= cx.n_patches() || !cx.alive(p)) return "not a live patch";
    const auto& cyc = cx.patch_arcs[p.v];
    if (cyc.size() <= 2) return str("patch ", p.v, " has ", cyc.size(), " arcs: not a quasi-pillow patch");
    const int k = nonempty_pair(cx, p);
    if (k < 0) return str("patch ", p.v, " does not have exactly two non-empty sides, opposite each other");
    for (const HalfArc h : cyc)
        if (cx.arc_length[h.arc().v] == 0)
            return str("patch ", p.v, " has the zero arc ", h.arc().v, " on a side: the bisection is not executable");
    const HalfArc first = cx.patch_side(p, k).front(), last = cx.patch_side(p, k + 2).back();
    if (cx.halfarc_from(first) != cx.halfarc_to(last))
        return str("patch ", p.v, ": sides ", k, " and ", k + 2, " do not meet at one corner node");
    if (cx.arc_length[first.arc().v] == Complex::kUnset || cx.arc_length[last.arc().v] == Complex::kUnset)
        return str("patch ", p.v, " has an arc without length");
    const std::int32_t d = std::min(cx.arc_length[first.arc().v], cx.arc_length[last.arc().v]);
    return can_cut_patch(cx, p, k, d);
}

PatchBisection plan_patch_bisection(const Complex& cx, Patch p) {
    PatchBisection bp;
    bp.p = p;
    bp.side = nonempty_pair(cx, p);
    bp.first = cx.patch_side(p, bp.side).front();
    bp.last = cx.patch_side(p, bp.side + 2).back();
    const std::int32_t lf = cx.arc_length[bp.first.arc().v], ll = cx.arc_length[bp.last.arc().v];
    bp.split = lf == ll ? 0 : lf > ll ? 1 : 2;
    bp.near_length = std::min(lf, ll);
    return bp;
}

// ---- connectivity ---------------------------------------------------------------------------------------

ArcSplit split_arc_connectivity(Complex& cx, Arc a, std::int32_t first_length, double param_fraction) {
    const Node n0 = cx.arc_node[a.v][0], n1 = cx.arc_node[a.v][1];
    const std::vector<Block> blocks = detail::blocks_around_nodes(cx, {n0, n1});
    const Node x = cx.add_node(cx.arc_flags[a.v] & flag_boundary);
    const Arc piece = cx.add_arc(x, n1, cx.arc_flags[a.v]);
    // a now ends at x
    std::erase(cx.node_halfarcs[n1.v], HalfArc(a, true));
    cx.arc_node[a.v][1] = x;
    cx.node_halfarcs[x.v].push_back(HalfArc(a, true));
    cx.arc_length[piece.v] = cx.arc_length[a.v] - first_length;
    cx.arc_length[a.v] = first_length;
    cx.arc_param_length[piece.v] = cx.arc_param_length[a.v] * (1.0 - param_fraction);
    cx.arc_param_length[a.v] *= param_fraction;
    std::vector<Patch> patches = cx.arc_patches[a.v];
    std::sort(patches.begin(), patches.end());
    patches.erase(std::unique(patches.begin(), patches.end()), patches.end());
    for (const Patch q : patches) {
        insert_piece(cx.patch_arcs[q.v], a, piece, &cx.patch_side_begin[q.v]);
        for (const HalfArc h : cx.patch_arcs[q.v])
            if (h.arc() == piece) cx.arc_patches[piece.v].push_back(q);
    }
    for (const Block b : blocks) {
        BlockFrame& f = cx.block_frame[b.v];
        for (int i = 0; i < 12; ++i)
            if (std::any_of(f.edge_arcs[i].begin(), f.edge_arcs[i].end(), [&](HalfArc h) { return h.arc() == a; })) {
                insert_piece(f.edge_arcs[i], a, piece, nullptr);
                f.edge_nodes[i].push_back(x);
            }
        for (int s = 0; s < 6; ++s)
            if (contains(f.side_arcs[s], a)) {
                f.side_arcs[s].push_back(piece);
                f.side_nodes[s].push_back(x);
            }
        detail::normalize_frame(f, cx);
    }
    return {x, piece};
}

namespace detail {

std::string split_edges_at_middle(TetMesh& m, std::vector<Edge> edges, ShiftStats& st, DirtyVerts& dirty,
                                  const std::string& what) {
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    for (const Edge e : edges) {
        const SplitEdgeResult r = split_edge(m, e, 0.5);
        if (!r.ok()) return str("splitting ", what, " failed: ", to_string(r.why));
        ++st.edge_splits;
        dirty.push_back(r.v);
    }
    return "";
}

}  // namespace detail

// ---- the operator ---------------------------------------------------------------------------------------

std::string bisect_patch(Complex& cx, TetMesh* m, Embedding* emb, Patch p, ShiftStats& st, DirtyVerts& dirty,
                         BisectResult* out) {
    const std::string why = can_bisect_patch(cx, p);
    if (!why.empty()) return why;
    const PatchBisection bp = plan_patch_bisection(cx, p);
    return cut_patch(cx, m, emb, p, bp.side, bp.near_length, st, dirty, out);
}

std::string cut_patch(Complex& cx, TetMesh* m, Embedding* emb, Patch p, int k, std::int32_t d, ShiftStats& st,
                      DirtyVerts& dirty, BisectResult* out) {
    if ((m == nullptr) != (emb == nullptr)) return "cut_patch: a mesh without its embedding (or the reverse)";
    const std::string why = can_cut_patch(cx, p, k, d);
    if (!why.empty()) return why;
    const PatchCut pc = plan_patch_cut(cx, p, k, d);
    std::array<Arc, 2> a;
    std::array<double, 2> fraction{0.5, 0.5};
    for (int e = 0; e < 2; ++e) {
        a[e] = pc.at[e].arc();
        const std::int32_t la = cx.arc_length[a[e].v];
        if (pc.split[e]) fraction[e] = static_cast<double>(pc.first_length[e]) / la;
    }
    // embedding first (the complex unchanged until everything that can fail has run)
    std::array<Vert, 2> vx;
    std::array<std::vector<Edge>, 2> beyond;
    std::vector<Edge> path;
    std::vector<HalfFace> hfs0;
    HalfFace seed;
    double c_length = 0;
    const auto fail = [&](const std::string& w) {
        for (const Vert v : vx)  // a split of a one-edge arc made a vertex no node took
            if (v.valid() && !emb->node_of(v).valid()) dirty.push_back(v);
        return str("patch bisection of ", p.v, " failed: ", w);
    };
    if (m) {
        for (int e = 0; e < 2; ++e)
            if (pc.split[e]) {
                const std::string w = place_split_vertex(*m, *emb, a[e], fraction[e], st, vx[e], fraction[e]);
                if (!w.empty()) return fail(w);
            }
        const Vert v_from = pc.split[0] ? vx[0] : emb->node_vert(pc.node[0]);
        const Vert v_to = pc.split[1] ? vx[1] : emb->node_vert(pc.node[1]);
        const std::string w = route_new_arc(*m, *emb, p, v_from, v_to, st, dirty, path);
        if (!w.empty()) return fail(w);
        for (const Edge e : path) c_length += edge_length(*m, e);
        emb->patch_halffaces(*m, p, hfs0);
        // after the refinement (which splits no arc edge): the split arcs' edges beyond their new vertex
        for (int e = 0; e < 2; ++e) {
            if (!pc.split[e]) continue;
            std::vector<Edge> edges;
            std::vector<Vert> verts;
            if (!emb->arc_path(*m, a[e], edges, verts)) return fail(str("arc ", a[e].v, " has a broken path"));
            const auto at = std::find(verts.begin(), verts.end() - 1, vx[e]);
            if (at == verts.end() - 1) return fail(str("the split vertex left arc ", a[e].v));
            beyond[e].assign(edges.begin() + (at - verts.begin()), edges.end());
        }
        // the face of p at side k's first edge at N0 lies on q's side of the new arc
        const HalfArc h0 = cx.patch_side(p, k).front();
        const Arc fa = h0.arc();
        const Edge e0 = h0.reversed() ? emb->arc_last(fa) : emb->arc_first(fa);
        seed = face_at_edge(*m, hfs0, e0);
        if (!seed.valid()) return fail(str("no face of the patch at edge ", e0.v));
    } else {
        for (const HalfArc h : cx.patch_side(p, side_mod(k + 3))) c_length += cx.arc_param_length[h.arc().v];
    }
    std::array<ArcSplit, 2> sp;
    for (int e = 0; e < 2; ++e)
        if (pc.split[e]) sp[e] = split_arc_connectivity(cx, a[e], pc.first_length[e], fraction[e]);
    const Bisected b = split_patch_connectivity(cx, pc, sp, c_length);
    if (m) embed_bisection(*m, *emb, b, p, vx, beyond, path, seed, hfs0, a);
    if (out) *out = {sp[0].node.valid() ? sp[0].node : sp[1].node, sp[0].node.valid() ? sp[0].piece : sp[1].piece,
                     b.c, b.q, sp[0].node.valid() ? sp[1].node : Node{}, sp[0].node.valid() ? sp[1].piece : Arc{}};
    return "";
}

}  // namespace hexc::collapse
