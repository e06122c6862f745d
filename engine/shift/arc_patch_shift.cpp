// ARCPATCHSHIFT (paper Alg. 1, Sec. 5.2.1, App. A.1-A.2) for a face with one or two arc edges: see shift.hpp.
#include <algorithm>
#include <array>

#include "mesh/ops.hpp"
#include "shift/detail.hpp"
#include "shift/shift.hpp"
#include "shift/wheel.hpp"

namespace hexc {

using local::edge_of;
using local::face_edge;
using shift_detail::free_vertex;
using shift_detail::Wheel;

namespace {

constexpr std::uint8_t kFixedArc = flag_feature | flag_singular | flag_critical;

/// 0: a patch that may move; 1: boundary; 2: feature (or otherwise critical). Fixed patches never sweep.
int fixed_kind(const Complex& cx, Patch p) {
    if (cx.is_boundary(p) || (cx.patch_flags[p.v] & flag_boundary)) return 1;
    if (cx.patch_flags[p.v] & (flag_feature | flag_critical)) return 2;
    return 0;
}

/// Which spokes sweep (by outer vertex, nearest f first, per side) and which takes f.
struct Plan {
    std::vector<Vert> plus, minus;
    Vert join;       ///< outer vertex of J's spoke
    Patch join_patch;
};

/// Chooses J and the sweeping spokes around the wheel (f at spoke j0, already out of every patch
/// in the caller's view: q0 is f's patch before the shift, or none). Refuses without changing anything.
ShiftRefusal plan_sweeps(const TetMesh& m, const Embedding& emb, const Wheel& w, int j0, Patch q0, Plan& plan) {
    const Complex& cx = emb.complex();
    std::vector<int> spokes;  // patch spokes other than f, in + order from f
    int join = -1;
    if (w.closed) {
        for (int d = 1; d < w.n_faces(); ++d)
            if (emb.patch_of(w.any(w.wrap(j0 + d))).valid()) spokes.push_back(w.wrap(j0 + d));
        if (spokes.empty()) return ShiftRefusal::not_incident;
        const int k0 = q0.valid() ? fixed_kind(cx, q0) : 0;
        int fixed = -1, n_fixed = 0;
        for (int i = 0; i < static_cast<int>(spokes.size()); ++i)
            if (fixed_kind(cx, emb.patch_of(w.any(spokes[i]))) != 0) ++n_fixed, fixed = i;
        int k = (static_cast<int>(spokes.size()) - 1) / 2;
        if (k0 != 0) {
            // a fixed q0 shrinks: the coplanar fixed neighbour of the same kind must grow by f
            if (n_fixed != 1 || fixed_kind(cx, emb.patch_of(w.any(spokes[fixed]))) != k0) return ShiftRefusal::fixed_cell;
            k = fixed;
        } else if (n_fixed != 0) {
            return ShiftRefusal::fixed_cell;
        }
        join = spokes[k];
        for (int i = 0; i < k; ++i) plan.plus.push_back(w.outer(m, spokes[i]));
        for (int i = static_cast<int>(spokes.size()) - 1; i > k; --i) plan.minus.push_back(w.outer(m, spokes[i]));
    } else {
        // a boundary arc across a boundary face: everything inside sweeps towards f, the far end takes f
        const int n = w.n_tets();
        if (j0 != 0 && j0 != n) return ShiftRefusal::boundary_cell;
        join = j0 == 0 ? n : 0;
        for (int s = 1; s < n; ++s) {
            const int i = j0 == 0 ? s : n - s;
            if (!emb.patch_of(w.any(i)).valid()) continue;
            if (fixed_kind(cx, emb.patch_of(w.any(i))) != 0) return ShiftRefusal::fixed_cell;
            (j0 == 0 ? plan.plus : plan.minus).push_back(w.outer(m, i));
        }
    }
    plan.join = w.outer(m, join);
    plan.join_patch = emb.patch_of(w.any(join));
    return plan.join_patch.valid() ? ShiftRefusal::none : ShiftRefusal::not_incident;
}

/// Rule III: whether the arc can move onto f's apex x without touching another cell. x must carry no
/// node or arc; off a patch, unless f is in a patch q0 (then x is inside q0 in a valid embedding).
bool apex_is_clean(const Embedding& emb, Vert x, Patch q0) {
    if (emb.node_of(x).valid() || emb.arc_edges_at(x) != 0) return false;
    return q0.valid() || emb.patch_faces_at(x) == 0;
}

/// Rule II for the run of tets between f (outer vertex w) and the spoke with outer vertex c on side
/// `sign`: splits one forbidden element and returns true, or returns false when the run is clean.
/// `fail` is set when a split was refused.
bool refine_run(TetMesh& m, const Embedding& emb, Wheel& wh, Vert w, Vert c, int sign, ShiftStats& st,
                DirtyVerts& dirty, bool& fail) {
    const int j0 = wh.find(m, w), jp = wh.find(m, c);
    const int len = wh.closed ? wh.wrap(sign * (jp - j0)) : sign * (jp - j0);
    for (int s = 1; s < len; ++s) {
        const int i = wh.wrap(j0 + sign * s);
        if (free_vertex(emb, wh.outer(m, i))) continue;
        const SplitFaceResult r = split_face(m, wh.any(i), Eigen::Vector3d::Constant(1.0 / 3.0));
        if (!r.ok()) return fail = true;
        ++st.face_splits, ++st.by_rule[1];
        dirty.push_back(r.v);
        return true;
    }
    if (len == 1) {
        const RingTet& r = wh.ring[sign > 0 ? j0 : wh.wrap(j0 - 1)];
        const Edge outer_edge = m.edge(r.t, edge_of[r.lc][r.ld]);
        if (emb.arc_of(outer_edge).valid() || emb.patch_faces_at(outer_edge) > 0) {
            const SplitTetResult sr = split_tet(m, r.t, Eigen::Vector4d::Constant(0.25));
            if (!sr.ok()) return fail = true;
            ++st.tet_splits, ++st.by_rule[1];
            dirty.push_back(sr.v);
            return true;
        }
    }
    return false;
}

/// Sweeps the patch of the spoke with outer vertex c across every tet between it and f (outer vertex w)
/// on side `sign`, nearest that spoke first; f itself never joins. Pre: the run is clean (refine_run).
void sweep_run(TetMesh& m, Embedding& emb, const Wheel& wh, Vert w, Vert c, int sign, ShiftStats& st) {
    const int j0 = wh.find(m, w), jp = wh.find(m, c);
    const int len = wh.closed ? wh.wrap(sign * (jp - j0)) : sign * (jp - j0);
    const Patch p = emb.patch_of(wh.any(jp));
    for (int s = len - 1; s >= 0; --s) {
        const int ti = sign > 0 ? wh.wrap(j0 + s) : wh.wrap(j0 - 1 - s);
        const RingTet& r = wh.ring[ti];
        shift_detail::toggle_tet(m, emb, p, r.t, s == 0 ? (sign > 0 ? r.ld : r.lc) : -1);
        ++st.patch_shifts;
    }
}

/// A half-face of patch p among the faces around edge x, seen from side 0, or invalid.
HalfFace side0_face_around(const TetMesh& m, const Embedding& emb, Edge x, Patch p) {
    if (!x.valid()) return {};
    Wheel wh;
    wh.load(m, x);
    for (int i = 0; i < wh.n_faces(); ++i)
        for (const HalfFace h : {wh.plus(i), wh.minus(i)})
            if (h.valid() && emb.halfpatch_of(h) == HalfPatch(p, 0)) return h;
    return {};
}

/// The last successor J takes f: f (outer vertex w around edge e) joins J's halfpatch as seen from the
/// region between f and J's spoke (outer vertex `join`), which the sweeps have moved into J's block.
void join_takes_face(const TetMesh& m, Embedding& emb, Edge e, Vert w, Vert join) {
    Wheel wh;
    wh.load(m, e);
    const int j0 = wh.find(m, w), jj = wh.find(m, join);
    const bool from_plus = wh.closed ? true : j0 == 0;  // region = tets j0 .. jj-1 (+) or jj .. j0-1 (-)
    if (from_plus) emb.assign_face(m, wh.plus(j0), emb.halfpatch_of(wh.minus(jj)));
    else emb.assign_face(m, wh.minus(j0), emb.halfpatch_of(wh.plus(jj)));
}

/// q0 (invalid: nothing to do) lost f: keeps its anchor on a side-0 face, found around g0 or g1 (edges of
/// f that q0 still has faces at).
void keep_patch_anchor(const TetMesh& m, Embedding& emb, Patch q0, Edge g0, Edge g1) {
    if (!q0.valid()) return;
    const HalfFace pa = emb.patch_anchor(q0);
    if (pa.valid() && emb.halfpatch_of(pa) == HalfPatch(q0, 0)) return;
    HalfFace h = side0_face_around(m, emb, g0, q0);
    if (!h.valid()) h = side0_face_around(m, emb, g1, q0);
    emb.set_patch_anchor(q0, h);
}

/// ARCSHIFT for the zipper: like arc_shift_base, except that edges of f on the companion arc (the
/// stationary arc of a pillow-patch collapse) stay the companion's: the moving arc coincides with it there.
/// Pre: f has an edge of a, its other edges are on no arc but the companion.
void arc_shift_beside(const TetMesh& m, Embedding& emb, Arc a, HalfFace f, ShiftStats& st) {
    for (const auto k : face_edge[lf_of(f)]) {
        const Edge x = m.edge(tet_of(f), k);
        const Arc y = emb.arc_of(x);
        if (y == a) emb.assign_edge(m, x, Arc{});
        else if (!y.valid()) emb.assign_edge(m, x, a);
    }
    if (emb.patch_of(f).valid()) emb.assign_face(m, f, HalfPatch{});
    ++st.arc_shifts;
}

/// ARCSHIFT of a across f, beside the companion arc when there is one.
ShiftRefusal arc_shift_with(const TetMesh& m, Embedding& emb, Arc a, Arc companion, HalfFace f, ShiftStats& st) {
    if (!companion.valid()) return arc_shift_base(m, emb, a, f, st);
    arc_shift_beside(m, emb, a, f, st);
    return ShiftRefusal::none;
}

/// Whether x is an inner vertex of arc c: no node, and every arc edge at x is c's.
bool inside_arc(const TetMesh& m, const Embedding& emb, Vert x, Arc c) {
    if (!c.valid() || emb.node_of(x).valid() || emb.arc_edges_at(x) == 0) return false;
    std::vector<Tet> star;
    m.vert_star(x, star);
    for (const Tet t : star)
        for (int k = 0; k < 6; ++k) {
            const Edge g = m.edge(t, k);
            if ((m.edge_v(g, 0) == x || m.edge_v(g, 1) == x) && emb.arc_of(g).valid() && emb.arc_of(g) != c) return false;
        }
    return true;
}

/// The patches of the faces around edge g other than the face with outer vertex `skip`, sorted.
std::vector<Patch> patches_around(const TetMesh& m, const Embedding& emb, Edge g, Vert skip) {
    Wheel wh;
    wh.load(m, g);
    std::vector<Patch> out;
    for (int i = 0; i < wh.n_faces(); ++i)
        if (wh.outer(m, i) != skip && emb.patch_of(wh.any(i)).valid()) out.push_back(emb.patch_of(wh.any(i)));
    std::sort(out.begin(), out.end());
    return out;
}

/// Whether every patch face at v belongs to patch j.
bool only_patch_at(const TetMesh& m, const Embedding& emb, Vert v, Patch j) {
    std::vector<Tet> star;
    m.vert_star(v, star);
    for (const Tet t : star)
        for (int lf = 0; lf < 4; ++lf) {
            const Patch p = emb.patch_of(hf(t, lf));
            if (p.valid() && p != j && m.vert(t, lf) != v) return false;
        }
    return true;
}

/// ARCPATCHSHIFT across f = (u, v, w) whose edges e1 = (u, v) and e2 = (v, w) are both on arc a (Alg. 1
/// with x = v): ARCSHIFT puts (u, w) on the arc instead; every patch around the arc at v but the last
/// successor J is lifted off v through its dome (the tets of its block at v between its fan and f, f a
/// wall of the dome), nearest f first per side of f in the wheel of e1 (the patches' fans at v run from
/// (v, u) to (v, w), so their order around e1 is their order around v); J then takes f and v ends inside
/// J. Rule III: when (u, w) lies on another arc or on a patch other than q0, f is split 1:3 at c and the
/// arc moves across (u, v, c) (one arc edge) and then across (c, v, w), whose edge (c, w) is free.
ArcPatchShiftResult shift_over_vertex(TetMesh& m, Embedding& emb, Arc a, HalfFace f, Edge e1, Edge e2, ShiftStats& st,
                                      DirtyVerts& dirty, Arc companion) {
    ArcPatchShiftResult res;
    auto refuse = [&](ShiftRefusal why) {
        res.why = why;
        return res;
    };
    auto fail = [&](const char* what) { return refuse(shift_detail::failed(res.stage, what)); };
    const Complex& cx = emb.complex();
    const Vert v = m.edge_v(e1, 0) == m.edge_v(e2, 0) || m.edge_v(e1, 0) == m.edge_v(e2, 1) ? m.edge_v(e1, 0) : m.edge_v(e1, 1);
    const Vert u = m.edge_v(e1, 0) == v ? m.edge_v(e1, 1) : m.edge_v(e1, 0);
    const Vert w = m.edge_v(e2, 0) == v ? m.edge_v(e2, 1) : m.edge_v(e2, 0);
    res.left = v;
    // v must be an inner vertex of the arc passing once (a loop's node, or an arc touching itself, stays)
    if (emb.node_of(v).valid() || emb.arc_edges_at(v) != 2) return refuse(ShiftRefusal::not_supported);
    const bool face_on_boundary = !m.opp(f).valid();
    const bool boundary_arc = (cx.arc_flags[a.v] & flag_boundary) != 0 || m.is_boundary(e1);
    if (boundary_arc != face_on_boundary) return refuse(ShiftRefusal::boundary_cell);
    // each patch around the arc at v once, with one fan from (v, u) to (v, w): the same patches around
    // e1 and e2, none twice (a patch on both sides of the arc would meet its own dome)
    const std::vector<Patch> around = patches_around(m, emb, e1, w);
    if (around != patches_around(m, emb, e2, u) || std::adjacent_find(around.begin(), around.end()) != around.end())
        return refuse(ShiftRefusal::not_supported);
    const Patch q0 = emb.patch_of(f);
    Wheel wh;
    wh.load(m, e1);
    Plan plan;
    if (const ShiftRefusal why = plan_sweeps(m, emb, wh, wh.find(m, w), q0, plan); why != ShiftRefusal::none)
        return refuse(why);
    res.successor = plan.join_patch;

    // ---- rule III: the arc's new edge (u, w) on another cell ----
    const Edge e3 = m.find_edge(u, w);
    // (beside a companion arc: landing on it is the zipper's aim, not an overlap)
    const bool on_companion = companion.valid() && emb.arc_of(e3) == companion;
    bool forbidden = emb.arc_of(e3).valid() && !on_companion;
    if (!on_companion) {
        Wheel w3;
        w3.load(m, e3);
        for (int i = 0; i < w3.n_faces(); ++i)
            if (const Patch p = emb.patch_of(w3.any(i)); p.valid() && p != q0) forbidden = true;
    }
    if (forbidden) {
        // a needle f (its vertices nearly collinear after earlier refinement) cannot be split: refuse now
        if (can_split_face(m, f, Eigen::Vector3d::Constant(1.0 / 3.0)) != Refusal::none)
            return refuse(ShiftRefusal::not_supported);
        const SplitFaceResult r = split_face(m, f, Eigen::Vector3d::Constant(1.0 / 3.0));
        if (!r.ok()) return fail("rule III: the split of f was refused");
        ++st.face_splits, ++st.by_rule[2];
        dirty.push_back(r.v);
        wh.load(m, e1);
        const ArcPatchShiftResult r1 = shift_detail::arc_patch_shift_beside(m, emb, a, wh.any(wh.find(m, r.v)), companion, st, dirty);
        if (!r1.ok() || r1.apex != r.v) return fail(r1.stage ? r1.stage : r1.ok() ? "rule III: apex moved" : to_string(r1.why));
        Wheel w2;
        w2.load(m, e2);
        const Edge e1c = m.find_edge(r.v, v);
        ArcPatchShiftResult r2 = shift_over_vertex(m, emb, a, w2.any(w2.find(m, r.v)), e1c, e2, st, dirty, companion);
        if (!r2.ok()) return fail(r2.stage ? r2.stage : "rule III: the shift across (c, v, w) was refused");
        r2.apex = r.v;
        r2.left = v;
        r2.swept += r1.swept;
        return r2;
    }

    // ---- ARCSHIFT: (u, v), (v, w) out, (u, w) in; f leaves q0 ----
    const Edge first0 = emb.arc_first(a), last0 = emb.arc_last(a);
    if (const ShiftRefusal why = arc_shift_with(m, emb, a, companion, f, st); why != ShiftRefusal::none) return refuse(why);
    // (beside a companion the moving arc's ends are the zipper's: it ends with no edges)
    if (!companion.valid())
        emb.set_arc_ends(a, first0 == e1 || first0 == e2 ? e3 : first0, last0 == e1 || last0 == e2 ? e3 : last0);

    // ---- lift every patch but J off v, nearest f first per side ----
    const shift_detail::DomeLimits lim{Vert{}, {u, w}};
    for (const int sign : {+1, -1})
        for (const Vert c : sign > 0 ? plan.plus : plan.minus) {
            wh.load(m, e1);
            const int jp = wh.find(m, c);
            if (jp < 0) return fail("lift: a planned patch left the wheel");
            const HalfFace near = sign > 0 ? wh.minus(jp) : wh.plus(jp);  // the spoke seen from f's side
            const ShiftRefusal why =
                shift_detail::dome_shift(m, emb, emb.patch_of(near), v, lim, tet_of(near), st, dirty, res.stage);
            if (why == ShiftRefusal::refinement_failed) return refuse(why);
            if (why != ShiftRefusal::none) return fail("lift: the dome cannot be shifted");
            ++res.swept;
        }

    join_takes_face(m, emb, e1, w, plan.join);
    keep_patch_anchor(m, emb, q0, e3, Edge{});
    if (!only_patch_at(m, emb, v, plan.join_patch)) return fail("a patch other than J stays at the skipped vertex");
    ++st.arc_patch_shifts;
    return res;
}

/// ARCPATCHSHIFT; `companion` (invalid: none): the stationary arc of a pillow-patch collapse, whose
/// edges and inner vertices the arc may land on (see shift_detail::arc_patch_shift_beside).
ArcPatchShiftResult arc_patch_shift_impl(TetMesh& m, Embedding& emb, Arc a, HalfFace f, ShiftStats& st,
                                         DirtyVerts& dirty, Vert node_apex, Arc companion) {
    ArcPatchShiftResult res;
    auto refuse = [&](ShiftRefusal why) {
        res.why = why;
        return res;
    };
    const Complex& cx = emb.complex();
    if (!a.valid() || a.v >= cx.n_arcs() || !f.valid() || !m.alive(tet_of(f))) return refuse(ShiftRefusal::bad_id);
    if (cx.arc_flags[a.v] & kFixedArc) return refuse(ShiftRefusal::fixed_cell);

    // ---- the arc edge e of f, the apex w, and the checks that need no mesh change ----
    const Tet t = tet_of(f);
    Edge e;
    int on_arc = 0;
    bool other_arc = false;  // an edge of f on another arc: rule III splits f
    for (const auto k : face_edge[lf_of(f)]) {
        const Edge x = m.edge(t, k);
        const Arc y = emb.arc_of(x);
        if (y == a) ++on_arc, e = x;
        else if (y.valid() && y != companion) other_arc = true;
    }
    if (on_arc == 0) return refuse(ShiftRefusal::not_incident);
    if (on_arc == 3) return refuse(ShiftRefusal::not_supported);  // the arc is f's boundary: a loop of 3 edges
    if (on_arc == 2) {
        Edge e1, e2;
        for (const auto k : face_edge[lf_of(f)])
            if (emb.arc_of(m.edge(t, k)) == a) (e1.valid() ? e2 : e1) = m.edge(t, k);
        return shift_over_vertex(m, emb, a, f, e1, e2, st, dirty, companion);
    }
    const Vert u = m.edge_v(e, 0), v = m.edge_v(e, 1);
    Vert w;
    for (const Vert x : m.hf_verts(f))
        if (x != u && x != v) w = x;
    const bool face_on_boundary = !m.opp(f).valid();
    const bool boundary_arc = (cx.arc_flags[a.v] & flag_boundary) != 0 || m.is_boundary(e);
    if (boundary_arc != face_on_boundary) return refuse(ShiftRefusal::boundary_cell);
    const Patch q0 = emb.patch_of(f);

    Wheel wh;
    wh.load(m, e);
    Plan plan;
    {
        // plan as if f were already out of q0: q0's spoke is f itself, never a candidate
        const ShiftRefusal why = plan_sweeps(m, emb, wh, wh.find(m, w), q0, plan);
        if (why != ShiftRefusal::none) return refuse(why);
    }
    res.successor = plan.join_patch;
    if (q0.valid() && plan.join_patch == q0) return refuse(ShiftRefusal::not_supported);  // q0 twice around e

    // ---- rule III, then ARCSHIFT ----
    HalfFace fh = f;
    const bool apex_ok = w == node_apex ? emb.node_of(w).valid()
                                        : apex_is_clean(emb, w, q0) || inside_arc(m, emb, w, companion);
    if (other_arc || !apex_ok) {
        const SplitFaceResult r = split_face(m, f, Eigen::Vector3d::Constant(1.0 / 3.0));
        if (!r.ok()) return refuse(shift_detail::failed(res.stage, "rule III: the split of f was refused"));
        ++st.face_splits, ++st.by_rule[2];
        dirty.push_back(r.v);
        w = r.v;
        wh.load(m, e);
        fh = wh.any(wh.find(m, w));
    }
    res.apex = w;
    const bool was_first = emb.arc_first(a) == e, was_last = emb.arc_last(a) == e;
    if (const ShiftRefusal why = arc_shift_with(m, emb, a, companion, fh, st); why != ShiftRefusal::none) return refuse(why);
    const Edge eu = m.find_edge(u, w), ev = m.find_edge(w, v);
    auto at = [&](Vert nv) { return nv == u ? eu : ev; };
    if (!companion.valid()) {
        const Edge first = was_first ? at(emb.node_vert(cx.arc_node[a.v][0])) : emb.arc_first(a);
        const Edge last = was_last ? at(emb.node_vert(cx.arc_node[a.v][1])) : emb.arc_last(a);
        emb.set_arc_ends(a, first, last);
    }

    // ---- rule II and the sweeps, side by side, nearest f first ----
    for (const int sign : {+1, -1}) {
        for (const Vert c : sign > 0 ? plan.plus : plan.minus) {
            bool fail = false;
            for (int guard = 0;; ++guard) {
                wh.load(m, e);
                if (guard > 256 || !refine_run(m, emb, wh, w, c, sign, st, dirty, fail) || fail) break;
            }
            if (fail) return refuse(shift_detail::failed(res.stage, "rule II: a split of the run was refused"));
            wh.load(m, e);
            sweep_run(m, emb, wh, w, c, sign, st);
            ++res.swept;
        }
    }

    join_takes_face(m, emb, e, w, plan.join);
    keep_patch_anchor(m, emb, q0, eu, ev);
    ++st.arc_patch_shifts;
    return res;
}

}  // namespace

ArcPatchShiftResult arc_patch_shift(TetMesh& m, Embedding& emb, Arc a, HalfFace f, ShiftStats& st,
                                    DirtyVerts& dirty, Vert node_apex) {
    return arc_patch_shift_impl(m, emb, a, f, st, dirty, node_apex, Arc{});
}

ArcPatchShiftResult shift_detail::arc_patch_shift_beside(TetMesh& m, Embedding& emb, Arc a, HalfFace f, Arc companion,
                                                         ShiftStats& st, DirtyVerts& dirty) {
    return arc_patch_shift_impl(m, emb, a, f, st, dirty, Vert{}, companion);
}

}  // namespace hexc
