// NODEARCPATCHSHIFT (paper Alg. 2, Sec. 5.2.2, App. A.2 rule I) and the dome lift-off it ends with.
#include <algorithm>
#include <array>
#include <utility>

#include "mesh/ops.hpp"
#include "shift/detail.hpp"
#include "shift/shift.hpp"
#include "shift/wheel.hpp"

namespace hexc {

using shift_detail::analyse_dome;
using shift_detail::dome_shift;
using shift_detail::DomeLimits;
using shift_detail::failed;
using shift_detail::Wheel;

namespace {

constexpr std::uint8_t kFixed = flag_feature | flag_singular | flag_critical;

/// The vertex of face h other than a and b.
Vert third(const TetMesh& m, HalfFace h, Vert a, Vert b) {
    for (const Vert x : m.hf_verts(h))
        if (x != a && x != b) return x;
    return {};
}

/// The edge (a, b) of face h (a and b two of its corners), read off h's tet in O(1).
/// Why not find_edge: that floods the star of a, and a is the old node vertex, whose star grows to
/// hundreds of tets under refinement; patch_fan called it per spoke (46% of a generated collapse).
Edge face_edge(const TetMesh& m, HalfFace h, Vert a, Vert b) {
    const Tet t = tet_of(h);
    return m.edge(t, local::edge_of[m.local_vert(t, a)][m.local_vert(t, b)]);
}

/// The other face of patch p around edge g than the one with outer vertex `not_x` (a half-face of it), or
/// invalid when g has not exactly two faces of p.
HalfFace other_patch_face(const TetMesh& m, const Embedding& emb, Edge g, Patch p, Vert a, Vert not_x) {
    Wheel w;
    w.load(m, g);
    HalfFace found;
    int n = 0;
    for (int i = 0; i < w.n_faces(); ++i) {
        const HalfFace h = w.any(i);
        if (emb.patch_of(h) != p) continue;
        ++n;
        if (third(m, h, a, m.edge_v(g, 0) == a ? m.edge_v(g, 1) : m.edge_v(g, 0)) != not_x) found = h;
    }
    return n == 2 ? found : HalfFace{};
}

/// The fan of patch p at v from face f0 (which has edge (v, w)) away from w: fan[0] = f0, each next face
/// shares the previous one's other spoke; ends at the first spoke on an arc (its arc in `arc`, the face
/// holding it last) or returns false (the fan closes, or p is not manifold there).
bool patch_fan(const TetMesh& m, const Embedding& emb, HalfFace f0, Vert v, Vert w, std::vector<HalfFace>& fan, Arc& arc) {
    const Patch p = emb.patch_of(f0);
    fan.assign(1, f0);
    Vert prev = w, x = third(m, f0, v, w);
    HalfFace cur = f0;  // holds the spoke (v, x)
    for (int guard = 0; guard < 4096; ++guard) {
        const Edge spoke = face_edge(m, cur, v, x);
        if (emb.arc_of(spoke).valid()) {
            arc = emb.arc_of(spoke);
            return true;
        }
        if (x == w) return false;  // closed fan: no arc of p at v
        const HalfFace next = other_patch_face(m, emb, spoke, p, v, prev);
        if (!next.valid()) return false;
        fan.push_back(next);
        prev = x;
        x = third(m, next, v, x);
        cur = next;
    }
    return false;
}

/// Whether the arc may not pass through x: x on a node or an arc (rule I's forbidden outer vertex).
bool forbidden_for_arc(const Embedding& emb, Vert x) { return emb.node_of(x).valid() || emb.arc_edges_at(x) != 0; }

/// Rule I for a fan at v (fan[0] at the node's new vertex w): every inner spoke (v, x) whose outer vertex
/// x is not inside the patch (on a node or an arc) is split at its midpoint. Returns true after a split;
/// `x0` (the outer vertex of fan[0] at edge (v, w)) follows when the split changed fan[0].
bool refine_fan(TetMesh& m, const Embedding& emb, const std::vector<HalfFace>& fan, Vert v, Vert w, ShiftStats& st,
                DirtyVerts& dirty, bool& fail, Vert& x0) {
    Vert prev = w;
    for (std::size_t j = 0; j + 1 < fan.size(); ++j) {
        const Vert x = third(m, fan[j], v, prev);  // spoke (v, x) is shared by fan[j] and fan[j + 1]
        if (!forbidden_for_arc(emb, x)) {
            prev = x;
            continue;
        }
        const Edge spoke = face_edge(m, fan[j], v, x);
        const SplitEdgeResult r = split_edge(m, spoke, 0.5);
        if (!r.ok()) return fail = true;
        ++st.edge_splits, ++st.by_rule[0];
        dirty.push_back(r.v);
        if (j == 0) x0 = r.v;  // fan[0] = (v, w, x) became (v, w, r.v)
        return true;
    }
    // the face at w: its edge (w, x) must not be on an arc (rule III for the last step)
    const Vert x = third(m, fan[0], v, w);
    if (emb.arc_of(face_edge(m, fan[0], w, x)).valid()) {
        const SplitFaceResult r = split_face(m, fan[0], Eigen::Vector3d::Constant(1.0 / 3.0));
        if (!r.ok()) return fail = true;
        ++st.face_splits, ++st.by_rule[2];
        dirty.push_back(r.v);
        x0 = r.v;  // the face at (v, w) is now (v, w, r.v)
        return true;
    }
    return false;
}

/// The splits refine_fan will make before the fan can be walked: forbidden outer vertices of inner
/// spokes, and the face at w when its edge (w, x) is on an arc. Each split frees what it splits (the new
/// vertex is inside the patch), so this is the exact count of rule I/III splits for this fan.
int fan_cost(const TetMesh& m, const Embedding& emb, const std::vector<HalfFace>& fan, Vert v, Vert w) {
    int n = 0;
    Vert prev = w;
    for (std::size_t j = 0; j + 1 < fan.size(); ++j) {
        const Vert x = third(m, fan[j], v, prev);
        n += forbidden_for_arc(emb, x);
        prev = x;
    }
    return n + emb.arc_of(face_edge(m, fan[0], w, third(m, fan[0], v, w))).valid();
}

/// The edge (v, x) of face h that is on arc a (the arc's edge at v in a fan's last face), or invalid.
Edge arc_edge_of(const TetMesh& m, const Embedding& emb, HalfFace h, Vert v, Arc a) {
    for (const Vert x : m.hf_verts(h))
        if (x != v && emb.arc_of(face_edge(m, h, v, x)) == a) return face_edge(m, h, v, x);
    return {};
}

/// The arc's end at vertex v given its node n moved (arc_node end index), or -1.
int end_at_node(const Complex& cx, Arc a, Node n) { return cx.arc_node[a.v][0] == n ? 0 : cx.arc_node[a.v][1] == n ? 1 : -1; }

/// Patch p's face at edge g (a half-face of it), or invalid; with `outer` valid, the one whose vertex off g
/// is `outer`.
HalfFace patch_face_at(const TetMesh& m, const Embedding& emb, Edge g, Patch p, Vert outer = {}) {
    Wheel w;
    w.load(m, g);
    for (int i = 0; i < w.n_faces(); ++i)
        if (emb.patch_of(w.any(i)) == p && (!outer.valid() || w.outer(m, i) == outer)) return w.any(i);
    return {};
}

/// Reconnects arc a (an end at node n, whose old vertex is v, new vertex w) along patch p's fan from its
/// edge at v to p's face at edge (v, w) whose outer vertex is x0 (p may have two faces at (v, w), whose
/// fans run to different arcs): rule I first, then one ARCPATCHSHIFT per fan face, farthest first (faces
/// are found again at every step: refinement renumbers them), then (v, w) leaves the arc.
ShiftRefusal reconnect_arc(TetMesh& m, Embedding& emb, Node n, Arc a, Patch p, Vert v, Vert w, Vert x0, ShiftStats& st,
                           DirtyVerts& dirty, const char*& stage) {
    const Edge e = m.find_edge(v, w);
    std::vector<HalfFace> fan;
    Arc found;
    // each round splits one inner spoke to a node or arc vertex, and the halves it makes are free, so the
    // rounds are bounded by the first fan's spokes (fans of hundreds of faces occur after long sequences)
    std::size_t limit = 0;
    for (std::size_t guard = 0;; ++guard) {
        const HalfFace f0 = patch_face_at(m, emb, e, p, x0);
        if (!f0.valid() || !patch_fan(m, emb, f0, v, w, fan, found) || found != a)
            return failed(stage, "reconnect: the fan from e no longer reaches the arc");
        if (guard == 0) limit = fan.size() + 16;
        if (guard > limit) return failed(stage, "reconnect: rule I does not end");
        bool fail = false;
        if (!refine_fan(m, emb, fan, v, w, st, dirty, fail, x0)) break;
        if (fail) return failed(stage, "reconnect: a rule-I split was refused");
    }
    // the arc's edge at v: the spoke of the fan's last face that is on the arc
    Edge g = arc_edge_of(m, emb, fan.back(), v, a);
    for (int guard = 0; guard < 4096; ++guard) {
        const HalfFace f = patch_face_at(m, emb, g, p);
        if (!f.valid()) return failed(stage, "reconnect: the patch has no face at the arc's edge");
        const Vert x = third(m, f, m.edge_v(g, 0), m.edge_v(g, 1));
        // the last step crosses e: a last successor that took e steps off it for the shift and back on after
        const Arc on_e = x == w ? emb.arc_of(e) : Arc{};
        if (on_e.valid()) emb.assign_edge(m, e, Arc{});
        const ArcPatchShiftResult r = arc_patch_shift(m, emb, a, f, st, dirty, x == w ? w : Vert{});
        if (!r.ok() || r.apex != x) {
            if (on_e.valid() && !emb.arc_of(e).valid()) emb.assign_edge(m, e, on_e);
            return failed(stage, !r.ok() ? "reconnect: an ARCPATCHSHIFT along the fan was refused"
                                         : "reconnect: rule III fired inside the fan");
        }
        if (x == w) {
            emb.assign_edge(m, e, on_e);
            const Vert y = m.edge_v(g, 0) == v ? m.edge_v(g, 1) : m.edge_v(g, 0);
            const Edge at_w = m.find_edge(w, y);
            if (end_at_node(emb.complex(), a, n) == 0) emb.set_arc_ends(a, at_w, emb.arc_last(a));
            else emb.set_arc_ends(a, emb.arc_first(a), at_w);
            return ShiftRefusal::none;
        }
        g = m.find_edge(v, x);
    }
    return failed(stage, "reconnect: the fan does not end");
}

/// Whether the old node vertex v (on no arc any more) is where it may stay: inside a block, or, on the
/// boundary, inside one boundary patch with no other patch at v.
/// With a last successor L (A.1), v stays on L: settled when L's edge at v is its only arc edge (e joins L
/// after the lift-off) and every patch at v is one of L's (they run along L through v).
bool v_settled(const TetMesh& m, const Embedding& emb, Vert v, bool boundary, Arc last) {
    const Complex& cx = emb.complex();
    if (last.valid()) {
        if (emb.arc_edges_at(v) != 1) return false;
        std::vector<Tet> star;
        m.vert_star(v, star);
        for (const Tet t : star)
            for (int lf = 0; lf < 4; ++lf) {
                const Patch p = emb.patch_of(hf(t, lf));
                if (p.valid() && m.vert(t, lf) != v &&
                    std::find(cx.arc_patches[last.v].begin(), cx.arc_patches[last.v].end(), p) == cx.arc_patches[last.v].end())
                    return false;
            }
        return true;
    }
    if (emb.patch_faces_at(v) == 0) return true;
    if (!boundary) return false;
    std::vector<Tet> star;
    m.vert_star(v, star);
    Patch only;
    for (const Tet t : star)
        for (int lf = 0; lf < 4; ++lf) {
            const Patch p = emb.patch_of(hf(t, lf));
            if (!p.valid() || m.vert(t, lf) == v) continue;
            if (only.valid() && p != only) return false;
            only = p;
        }
    return cx.is_boundary(only) || (cx.patch_flags[only.v] & flag_feature);
}

}  // namespace

NodeArcPatchShiftResult node_arc_patch_shift(TetMesh& m, Embedding& emb, Node n, Edge e, ShiftStats& st,
                                             DirtyVerts& dirty, Arc last, bool cheapest_fan) {
    NodeArcPatchShiftResult res;
    auto refuse = [&](ShiftRefusal why) {
        res.why = why;
        return res;
    };
    const Complex& cx = emb.complex();
    if (!n.valid() || n.v >= cx.n_nodes() || !m.alive(e)) return refuse(ShiftRefusal::bad_id);
    const Vert v = emb.node_vert(n);
    if (m.edge_v(e, 0) != v && m.edge_v(e, 1) != v) return refuse(ShiftRefusal::not_incident);
    const Vert w = m.edge_v(e, 0) == v ? m.edge_v(e, 1) : m.edge_v(e, 0);
    if (cx.node_flags[n.v] & kFixed) return refuse(ShiftRefusal::fixed_cell);
    const Arc a0 = emb.arc_of(e);
    // along one of its arcs, one edge: the arc's end edge at n, and not onto another node
    if (!a0.valid()) return refuse(ShiftRefusal::not_supported);
    const int end0 = end_at_node(cx, a0, n);
    if (end0 < 0 || (end0 == 0 ? emb.arc_first(a0) : emb.arc_last(a0)) != e) return refuse(ShiftRefusal::not_incident);
    if (cx.arc_node[a0.v][0] == cx.arc_node[a0.v][1]) return refuse(ShiftRefusal::not_supported);  // a loop
    if (emb.node_of(w).valid()) return refuse(ShiftRefusal::not_supported);  // the arc collapse's last edge
    // A.1: a boundary node moves only along a boundary edge; its boundary patches stay on the boundary
    // (ARCPATCHSHIFT keeps boundary arcs in boundary patches) and are never lifted off
    const bool on_boundary = m.is_boundary(v);
    if (on_boundary && !m.is_boundary(e)) return refuse(ShiftRefusal::boundary_cell);
    // the same on a feature surface (App. B: features are kept like the boundary): an interior node whose
    // arc a0 lies in a feature surface moves within it; feature patches are never lifted, arcs in the
    // surface are reconnected through feature patches only, and v ends inside one feature patch
    // (a feature patch on the boundary is a boundary patch here: it never leaves the boundary anyway)
    auto feature = [&](Patch p) { return (cx.patch_flags[p.v] & flag_feature) != 0 && !cx.is_boundary(p); };
    const bool surface = !on_boundary && !last.valid() &&
                         std::any_of(cx.arc_patches[a0.v].begin(), cx.arc_patches[a0.v].end(), feature);
    const bool boundary = on_boundary || surface;  // v stays inside a kept surface: boundary or feature
    // the last successor (A.1): another arc of n, not a loop; it takes e instead of being shifted
    auto on_last = [&](Patch p) {
        return last.valid() && std::find(cx.arc_patches[last.v].begin(), cx.arc_patches[last.v].end(), p) !=
                                   cx.arc_patches[last.v].end();
    };
    if (last.valid()) {
        if (last.v >= cx.n_arcs() || last == a0 || end_at_node(cx, last, n) < 0) return refuse(ShiftRefusal::not_incident);
        if (cx.arc_node[last.v][0] == cx.arc_node[last.v][1]) return refuse(ShiftRefusal::not_supported);
    }
    // a fixed patch never moves; one along the last successor stays where it is
    auto fixed_patch = [&](Patch p) {
        return !on_last(p) && !(surface && feature(p)) && (cx.patch_flags[p.v] & kFixed) && !cx.is_boundary(p);
    };
    // every other cell at n moves: none may be fixed, and none may be a loop at n
    for (const HalfArc h : cx.node_halfarcs[n.v]) {
        const Arc a = h.arc();
        if (a == a0 || a == last) continue;
        if ((cx.arc_flags[a.v] & kFixed) || cx.arc_node[a.v][0] == cx.arc_node[a.v][1]) return refuse(ShiftRefusal::fixed_cell);
        for (const Patch p : cx.arc_patches[a.v])
            if (fixed_patch(p)) return refuse(ShiftRefusal::fixed_cell);
    }
    {
        std::vector<Tet> star;
        m.vert_star(v, star);
        for (const Tet t : star)
            for (int lf = 0; lf < 4; ++lf) {
                const Patch p = emb.patch_of(hf(t, lf));
                if (p.valid() && fixed_patch(p)) return refuse(ShiftRefusal::fixed_cell);
            }
    }

    // ---- NODESHIFT ----
    if (const ShiftRefusal why = node_shift_base(m, emb, n, e, st); why != ShiftRefusal::none) return refuse(why);
    {
        // a0 now ends at w: its edge there
        std::vector<Tet> star;
        m.vert_star(w, star);
        Edge at_w;
        for (const Tet t : star)
            for (int k = 0; k < 6; ++k)
                if (emb.arc_of(m.edge(t, k)) == a0 && (m.edge_v(m.edge(t, k), 0) == w || m.edge_v(m.edge(t, k), 1) == w))
                    at_w = m.edge(t, k);
        if (end0 == 0) emb.set_arc_ends(a0, at_w, emb.arc_last(a0));
        else emb.set_arc_ends(a0, emb.arc_first(a0), at_w);
    }

    // ---- reconnect arcs through the patches at e, then lift patches off v, until v is free ----
    std::vector<HalfFace> fan;
    std::vector<Tet> star;
    for (int round = 0;; ++round) {
        if (round > 64) return refuse(failed(res.stage, "more than 64 rounds"));
        bool changed = false;
        // every fan of a patch at e that reaches an arc of n still to reconnect; the one that needs the
        // fewest rule I/III splits goes first, then the shortest (fewer ARCPATCHSHIFTs, so fewer rule-II
        // sweeps), then wheel order. Any of them is a legal reconnection: Alg. 2 leaves the order open,
        // and for an arc between several patches at e the patch that carries it.
        Wheel wh;
        wh.load(m, e);
        int best_i = -1;
        std::pair<int, std::size_t> best_cost;
        Arc best_a;
        Patch best_fp;
        Vert best_x0;
        for (int i = 0; i < wh.n_faces(); ++i) {
            const HalfFace f0 = wh.any(i);
            Arc a;
            if (!emb.patch_of(f0).valid() || !patch_fan(m, emb, f0, v, w, fan, a)) continue;
            if (end_at_node(cx, a, n) < 0 || a == last) continue;  // passing by, or the last successor
            // A.1: a boundary arc is reconnected through a boundary patch only (else it would leave the boundary;
            // ARCPATCHSHIFT refuses it). Boundary by flag or, as ARCPATCHSHIFT decides, by its edge at v: with
            // the cheapest fan first, an interior patch's fan to an unflagged boundary arc can come first.
            if (((cx.arc_flags[a.v] & flag_boundary) || m.is_boundary(arc_edge_of(m, emb, fan.back(), v, a))) &&
                !cx.is_boundary(emb.patch_of(f0)))
                continue;
            // and an arc in the feature surface through a feature patch only
            if (surface && std::any_of(cx.arc_patches[a.v].begin(), cx.arc_patches[a.v].end(), feature) &&
                !feature(emb.patch_of(f0)))
                continue;
            const std::pair<int, std::size_t> cost{fan_cost(m, emb, fan, v, w), fan.size()};
            if (best_i >= 0 && cost >= best_cost) continue;
            best_i = i, best_cost = cost, best_a = a, best_fp = emb.patch_of(f0), best_x0 = wh.outer(m, i);
            if (!cheapest_fan) break;  // the first fan found (the order before 2026-12-22)
        }
        if (best_i >= 0) {
            const ShiftRefusal why = reconnect_arc(m, emb, n, best_a, best_fp, v, w, best_x0, st, dirty, res.stage);
            if (why != ShiftRefusal::none) return refuse(why);
            ++res.arcs_reconnected;
            changed = true;
        }
        if (changed) continue;
        if (v_settled(m, emb, v, boundary, last)) break;
        // patches still at v: lift one off through the dome that needs the least refinement
        m.vert_star(v, star);
        Tet best_t;
        Patch best_p;
        int best = -1;
        std::vector<Tet> dome;
        std::vector<Vert> rim;
        std::vector<HalfPatch> tried;
        for (const Tet t : star)
            for (int lf = 0; lf < 4; ++lf) {
                const HalfPatch hp = emb.halfpatch_of(hf(t, lf));
                if (!hp.valid() || m.vert(t, lf) == v || std::find(tried.begin(), tried.end(), hp) != tried.end()) continue;
                if (cx.is_boundary(hp.patch())) continue;  // boundary patches never leave the boundary
                if (surface && feature(hp.patch())) continue;  // nor feature patches their surface
                if (on_last(hp.patch())) continue;         // the last successor's patches run through v
                tried.push_back(hp);
                const int cost = analyse_dome(m, emb, hp.patch(), v, DomeLimits{w, {}}, t, dome, rim);
                if (cost >= 0 && (best < 0 || cost < best)) best = cost, best_t = t, best_p = hp.patch();
            }
        if (best < 0) break;
        const ShiftRefusal why = dome_shift(m, emb, best_p, v, DomeLimits{w, {}}, best_t, st, dirty, res.stage);
        if (why != ShiftRefusal::none) return refuse(why == ShiftRefusal::refinement_failed ? why : failed(res.stage, "dome: the chosen dome became unshiftable"));
        ++res.domes;
    }
    if (emb.arc_edges_at(v) != (last.valid() ? 1u : 0u))
        return refuse(failed(res.stage, "an arc of the node is not reachable through a patch at e (arcs through blocks: not yet)"));
    if (!v_settled(m, emb, v, boundary, last))
        return refuse(failed(res.stage, "a patch stays at the old vertex: no shiftable dome"));
    if (last.valid()) {
        // A.1: the last successor just takes the traversed edge; it now ends at w and passes through v
        emb.assign_edge(m, e, last);
        if (end_at_node(cx, last, n) == 0) emb.set_arc_ends(last, e, emb.arc_last(last));
        else emb.set_arc_ends(last, emb.arc_first(last), e);
    }
    ++st.node_arc_patch_shifts;
    return res;
}

}  // namespace hexc
