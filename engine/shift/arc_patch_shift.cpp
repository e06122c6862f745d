// ARCPATCHSHIFT (paper Alg. 1, Sec. 5.2.1, App. A.1-A.2) for a face with one arc edge: see shift.hpp.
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

}  // namespace

ArcPatchShiftResult arc_patch_shift(TetMesh& m, Embedding& emb, Arc a, HalfFace f, ShiftStats& st,
                                    DirtyVerts& dirty, Vert node_apex) {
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
        else if (y.valid()) other_arc = true;
    }
    if (on_arc == 0) return refuse(ShiftRefusal::not_incident);
    if (on_arc == 2) return refuse(ShiftRefusal::not_supported);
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
    const bool apex_ok = w == node_apex ? emb.node_of(w).valid() : apex_is_clean(emb, w, q0);
    if (other_arc || !apex_ok) {
        const SplitFaceResult r = split_face(m, f, Eigen::Vector3d::Constant(1.0 / 3.0));
        if (!r.ok()) return refuse(ShiftRefusal::refinement_failed);
        ++st.face_splits, ++st.by_rule[2];
        dirty.push_back(r.v);
        w = r.v;
        wh.load(m, e);
        fh = wh.any(wh.find(m, w));
    }
    res.apex = w;
    const bool was_first = emb.arc_first(a) == e, was_last = emb.arc_last(a) == e;
    if (const ShiftRefusal why = arc_shift_base(m, emb, a, fh, st); why != ShiftRefusal::none) return refuse(why);
    const Edge eu = m.find_edge(u, w), ev = m.find_edge(w, v);
    auto at = [&](Vert nv) { return nv == u ? eu : ev; };
    const Edge first = was_first ? at(emb.node_vert(cx.arc_node[a.v][0])) : emb.arc_first(a);
    const Edge last = was_last ? at(emb.node_vert(cx.arc_node[a.v][1])) : emb.arc_last(a);
    emb.set_arc_ends(a, first, last);

    // ---- rule II and the sweeps, side by side, nearest f first ----
    for (const int sign : {+1, -1}) {
        for (const Vert c : sign > 0 ? plan.plus : plan.minus) {
            bool fail = false;
            for (int guard = 0;; ++guard) {
                wh.load(m, e);
                if (guard > 256 || !refine_run(m, emb, wh, w, c, sign, st, dirty, fail) || fail) break;
            }
            if (fail) return refuse(ShiftRefusal::refinement_failed);
            wh.load(m, e);
            sweep_run(m, emb, wh, w, c, sign, st);
            ++res.swept;
        }
    }

    // ---- the last successor J takes f, seen from the region between f and J's spoke ----
    wh.load(m, e);
    const int j0 = wh.find(m, w), jj = wh.find(m, plan.join);
    const bool from_plus = wh.closed ? true : j0 == 0;  // region = tets j0 .. jj-1 (+) or jj .. j0-1 (-)
    if (from_plus) emb.assign_face(m, wh.plus(j0), emb.halfpatch_of(wh.minus(jj)));
    else emb.assign_face(m, wh.minus(j0), emb.halfpatch_of(wh.plus(jj)));

    // ---- q0 lost f: keep its anchor on a side-0 face ----
    if (q0.valid()) {
        const HalfFace pa = emb.patch_anchor(q0);
        if (!pa.valid() || emb.halfpatch_of(pa) != HalfPatch(q0, 0)) {
            HalfFace h = side0_face_around(m, emb, eu, q0);
            if (!h.valid()) h = side0_face_around(m, emb, ev, q0);
            emb.set_patch_anchor(q0, h);
        }
    }
    ++st.arc_patch_shifts;
    return res;
}

}  // namespace hexc
