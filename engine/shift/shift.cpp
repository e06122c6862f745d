#include "shift/shift.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/small_map.hpp"
#include "mesh/ops.hpp"
#include "shift/detail.hpp"

namespace hexc {

using local::edge_of;
using local::face_edge;
using shift_detail::star_quality;
using shift_detail::StarCorners;

const char* to_string(ShiftRefusal r) {
    switch (r) {
        case ShiftRefusal::none: return "none";
        case ShiftRefusal::bad_id: return "bad_id";
        case ShiftRefusal::not_incident: return "not_incident";
        case ShiftRefusal::boundary_cell: return "boundary_cell";
        case ShiftRefusal::fixed_cell: return "fixed_cell";
        case ShiftRefusal::overlap: return "overlap";
        case ShiftRefusal::refinement_failed: return "refinement_failed";
        case ShiftRefusal::not_supported: return "not_supported";
    }
    return "?";
}

namespace {

/// The local face of c lying in patch p, or -1; `count` gets how many faces of c are in p.
int face_in_patch(const Embedding& emb, Tet c, Patch p, int& count) {
    int lf_found = -1;
    count = 0;
    for (int lf = 0; lf < 4; ++lf)
        if (emb.patch_of(hf(c, lf)) == p) {
            ++count;
            if (lf_found < 0) lf_found = lf;
        }
    return lf_found;
}

}  // namespace

// ---- base operators ---------------------------------------------------------------------------------

ShiftRefusal node_shift_base(const TetMesh& m, Embedding& emb, Node n, Edge e, ShiftStats& st) {
    if (!n.valid() || n.v >= emb.complex().n_nodes() || !m.alive(e)) return ShiftRefusal::bad_id;
    const Vert v = emb.node_vert(n);
    if (m.edge_v(e, 0) != v && m.edge_v(e, 1) != v) return ShiftRefusal::not_incident;
    const Vert w = m.edge_v(e, 0) == v ? m.edge_v(e, 1) : m.edge_v(e, 0);
    if (emb.node_of(w).valid()) return ShiftRefusal::overlap;
    emb.move_node(n, w);
    const Arc a = emb.arc_of(e);
    if (a.valid()) emb.assign_edge(m, e, Arc{});
    ++st.node_shifts;
    return ShiftRefusal::none;
}

ShiftRefusal arc_shift_base(const TetMesh& m, Embedding& emb, Arc a, HalfFace f, ShiftStats& st) {
    if (!a.valid() || a.v >= emb.complex().n_arcs() || !m.alive(tet_of(f))) return ShiftRefusal::bad_id;
    const Tet t = tet_of(f);
    const int lf = lf_of(f);
    int on_arc = 0;
    for (const auto k : face_edge[lf]) {
        const Arc x = emb.arc_of(m.edge(t, k));
        if (x == a) ++on_arc;
        else if (x.valid()) return ShiftRefusal::overlap;
    }
    if (on_arc == 0) return ShiftRefusal::not_incident;
    for (const auto k : face_edge[lf]) {
        const Edge e = m.edge(t, k);
        emb.assign_edge(m, e, emb.arc_of(e) == a ? Arc{} : a);
    }
    if (emb.patch_of(f).valid()) emb.assign_face(m, f, HalfPatch{});
    ++st.arc_shifts;
    return ShiftRefusal::none;
}

ShiftRefusal patch_shift_base(TetMesh& m, Embedding& emb, Patch p, Tet c, ShiftStats& st) {
    const Complex& cx = emb.complex();
    if (!p.valid() || p.v >= cx.n_patches() || !m.alive(c)) return ShiftRefusal::bad_id;
    if (cx.is_boundary(p)) return ShiftRefusal::boundary_cell;
    int count = 0;
    if (face_in_patch(emb, c, p, count) < 0) return ShiftRefusal::not_incident;
    for (int lf = 0; lf < 4; ++lf) {
        const Patch q = emb.patch_of(hf(c, lf));
        if (q.valid() && q != p) return ShiftRefusal::overlap;
    }
    shift_detail::toggle_tet(m, emb, p, c, -1);
    ++st.patch_shifts;
    return ShiftRefusal::none;
}

namespace shift_detail {

namespace {

/// Re-expresses c's corners in a neighbour chart: the corners of the faces in `ref` (a bit per local face)
/// take the neighbour's values across them, the others follow by rotation `r` pinned at a known corner.
void transport_core(TetMesh& m, RotId r, Tet c, unsigned ref) {
    std::array<Vec3, 4> uvw;
    std::array<bool, 4> known{};
    int x0 = -1;
    for (int lf = 0; lf < 4; ++lf) {
        const HalfFace o = m.opp(hf(c, lf));
        if (!(ref >> lf & 1u) || !o.valid()) continue;
        const Tet n = tet_of(o);
        for (int i = 0; i < 4; ++i) {
            if (i == lf || known[i]) continue;
            uvw[i] = m.tet_uvw[4 * n.v + m.local_vert(n, m.vert(c, i))];
            known[i] = true;
            x0 = i;
        }
    }
    if (x0 < 0) return;
    const Rotation& rot = kCubeRotations[r];
    for (int i = 0; i < 4; ++i) {
        if (known[i]) continue;
        const Vec3 d = m.tet_uvw[4 * c.v + i] - m.tet_uvw[4 * c.v + x0];
        for (int k = 0; k < 3; ++k) uvw[i][k] = uvw[x0][k] + rot.sign[k] * d[rot.src[k]];
    }
    for (int i = 0; i < 4; ++i) m.tet_uvw[4 * c.v + i] = uvw[i];
}

/// The rotation from block s's frame of p to block 1-s's.
RotId crossing(const Complex& cx, Patch p, int s) {
    return s == 0 ? cx.patch_rotation[p.v] : rot_inverse(cx.patch_rotation[p.v]);
}

}  // namespace

void transport_chart(TetMesh& m, const Embedding& emb, Patch p, int s, Tet c) {
    if (m.tet_uvw.empty()) return;
    unsigned ref = 0;
    for (int lf = 0; lf < 4; ++lf) ref |= (emb.patch_of(hf(c, lf)) == p ? 1u : 0u) << lf;
    transport_core(m, crossing(emb.complex(), p, s), c, ref);
}

void transport_chart_from(TetMesh& m, const Embedding& emb, Patch p, int s, Tet c, int lf) {
    if (m.tet_uvw.empty()) return;
    transport_core(m, crossing(emb.complex(), p, s), c, 1u << lf);
}

void toggle_tet(TetMesh& m, Embedding& emb, Patch p, Tet c, int exclude_lf) {
    const Complex& cx = emb.complex();
    int count = 0;
    const int lf0 = face_in_patch(emb, c, p, count);
    const int s = emb.halfpatch_of(hf(c, lf0)).side();  // c sees p from side s, so c is in patch_block[p][s]
    const Block from = cx.patch_block[p.v][s], to = cx.patch_block[p.v][1 - s];
    transport_chart(m, emb, p, s, c);  // c joins `to`: its corners in that block's chart
    HalfFace new_side0;
    Tet from_neighbour;
    for (int lf = 0; lf < 4; ++lf) {
        const HalfFace h = hf(c, lf);
        if (emb.patch_of(h) == p) {
            emb.assign_face(m, h, HalfPatch{});
            continue;
        }
        if (lf == exclude_lf) continue;
        emb.assign_face(m, h, HalfPatch(p, 1 - s));  // c, now in `to`, sees p from side 1 - s
        const HalfFace o = m.opp(h);
        new_side0 = s == 1 ? h : o;  // the half-face facing patch_block[p][0]
        if (o.valid()) from_neighbour = tet_of(o);
    }
    emb.move_tet(c, to);
    // anchors: the block that lost c keeps a neighbour across a new patch face; p keeps a side-0 face
    if (emb.block_anchor(from) == c && from_neighbour.valid()) emb.set_block_anchor(from, from_neighbour);
    const HalfFace pa = emb.patch_anchor(p);
    if ((!pa.valid() || emb.halfpatch_of(pa) != HalfPatch(p, 0)) && new_side0.valid()) emb.set_patch_anchor(p, new_side0);
}

bool free_vertex(const Embedding& emb, Vert v) {
    return !emb.node_of(v).valid() && emb.arc_edges_at(v) == 0 && emb.patch_faces_at(v) == 0;
}

}  // namespace shift_detail

// ---- main operators ---------------------------------------------------------------------------------

bool patch_shift_is_clean(const TetMesh& m, const Embedding& emb, Patch p, Tet c) {
    std::array<bool, 4> in{};
    int k = 0, side = -1;
    for (int lf = 0; lf < 4; ++lf) {
        const HalfPatch hp = emb.halfpatch_of(hf(c, lf));
        in[lf] = hp.valid() && hp.patch() == p;
        if (!in[lf]) continue;
        ++k;
        if (side >= 0 && hp.side() != side) return false;  // c sees p from both sides
        side = hp.side();
    }
    auto edge_between = [&](int a, int b) { return m.edge(c, edge_of[a][b]); };
    if (k == 1) {
        for (int lf = 0; lf < 4; ++lf)
            if (in[lf]) return shift_detail::free_vertex(emb, m.vert(c, lf));
    }
    if (k == 2) {
        // faces lf in p are opposite vertices i, j: they share the edge of the other two vertices
        int i = -1, j = -1, u = -1, w = -1;
        for (int lf = 0; lf < 4; ++lf) (in[lf] ? (i < 0 ? i : j) : (u < 0 ? u : w)) = lf;
        const Edge leaving = edge_between(u, w), joining = edge_between(i, j);
        return !emb.arc_of(leaving).valid() && emb.patch_faces_at(leaving) == 2 && !emb.arc_of(joining).valid() &&
               emb.patch_faces_at(joining) == 0;
    }
    if (k == 3) {
        for (int lf = 0; lf < 4; ++lf)
            if (!in[lf]) {
                const Vert x = m.vert(c, lf);
                return !emb.node_of(x).valid() && emb.arc_edges_at(x) == 0 && emb.patch_faces_at(x) == 3;
            }
    }
    return false;
}

PatchShiftResult patch_shift(TetMesh& m, Embedding& emb, Patch p, Tet c, ShiftStats& st, DirtyVerts& dirty) {
    PatchShiftResult r;
    const Complex& cx = emb.complex();
    if (!p.valid() || p.v >= cx.n_patches() || !m.alive(c)) {
        r.why = ShiftRefusal::bad_id;
        return r;
    }
    if (cx.is_boundary(p)) {
        r.why = ShiftRefusal::boundary_cell;
        return r;
    }
    if (cx.patch_flags[p.v] & flag_feature) {
        r.why = ShiftRefusal::fixed_cell;
        return r;
    }
    int count = 0;
    const int lf = face_in_patch(emb, c, p, count);
    if (lf < 0) {
        r.why = ShiftRefusal::not_incident;
        return r;
    }
    Tet target = c;
    // Rule IV: when the toggle would make elements overlap another cell (or fold p onto itself), a 1:4
    // split gives a child on the face lf whose apex is the new, free vertex: shift across that instead.
    if (!patch_shift_is_clean(m, emb, p, c)) {
        const SplitTetResult sr = split_tet(m, c, Eigen::Vector4d::Constant(0.25));
        if (!sr.ok()) {
            r.why = ShiftRefusal::refinement_failed;
            return r;
        }
        ++st.tet_splits, ++st.by_rule[3];
        dirty.push_back(sr.v);
        target = sr.tets[lf];  // child lf keeps face lf (F) and has the new vertex as its apex
        r.refined = true;
    }
    r.why = patch_shift_base(m, emb, p, target, st);
    r.shifted = target;
    return r;
}

// ---- de-refinement ----------------------------------------------------------------------------------

namespace {

/// How a try to remove a vertex ended: `pinned` when no collapse was tried — the cell rules or the
/// shapes refused every candidate, so the outcome depends on the vertex's star, its corners' positions
/// and the tags at the vertex only, and a retry before any of them changes ends the same way;
/// `refused` when collapse_edge refused every ranked candidate (that also reads the other ends' stars).
enum class Attempt { removed, pinned, refused };

/// Removes refinement vertex v by the allowed edge collapse that leaves the best-shaped star, unless that
/// star would be worse than both the current one and kMinQuality (slivers would make later splits fail
/// in floating point).
/// `emb`: the mesh's listener when it is the embedding. Its cell rules (Embedding::move_rule, O(1)) are
/// read once before anything is scored: a node is not scored at all, and only the edges they admit (an
/// arc vertex's arc edges, a patch vertex's patch edges on no arc) are scored and tried. Every other
/// candidate would be vetoed inside collapse_edge after its full check, so the choice is the same, at a
/// fraction of the cost (s15c's collapse: 5 238 collapse_edge calls in de-refinement before, 2 225 now).
Attempt remove_refinement_vertex(TetMesh& m, const Embedding* emb, Vert v, std::vector<Tet>& star, StarCorners& sc,
                                 std::vector<Edge>& cand, std::vector<std::pair<double, Edge>>& ranked) {
    constexpr double kMinQuality = 1e-2;
    Embedding::MoveRule rule;  // anywhere: no embedding listens
    if (emb && (rule = emb->move_rule(v)).kind == Embedding::MoveRule::nowhere && !rule.merge.valid())
        return Attempt::pinned;
    m.vert_star(v, star);
    cand.clear();
    for (const Tet t : star) {
        const int lv = m.local_vert(t, v);
        for (int c = 0; c < 4; ++c) {
            if (c == lv) continue;  // edge_of[lv][lv] is no edge (0xff): never read it
            const Edge e = m.edge(t, edge_of[lv][c]);
            if ((!emb || emb->admits(rule, e)) && std::find(cand.begin(), cand.end(), e) == cand.end())
                cand.push_back(e);
        }
    }
    if (cand.empty()) return Attempt::pinned;
    sc.gather(m, star, v);
    // geometry first (cheap), then the full checks in decreasing shape order: the first allowed is the best
    const double floor_q = std::min(star_quality(m, sc, Vert{}), kMinQuality);
    ranked.clear();
    for (const Edge e : cand) {
        const Vert x = m.edge_v(e, 0) == v ? m.edge_v(e, 1) : m.edge_v(e, 0);
        const double q = star_quality(m, sc, x, floor_q);
        if (q >= floor_q) ranked.emplace_back(q, e);
    }
    // stable on ties: star order decides, so the result is deterministic
    std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    for (const auto& [q, e] : ranked)  // collapse_edge checks first and refuses changing nothing
        if (collapse_edge(m, e, v).ok()) return Attempt::removed;
    return ranked.empty() ? Attempt::pinned : Attempt::refused;
}

/// The state of de-refinement passes that run back to back with no other change to the mesh in between
/// (one derefine call, or all of derefine_listed's): the scratch buffers, and which vertices ended
/// `pinned` and have not been touched by a collapse since. Such a vertex is not tried again: its try
/// would read the same star and tags and refuse again. A collapse of `from` changes only the stars and
/// tags of the vertices of star(from) (its tets, their edges and faces all contain `from`, or are the
/// kept edges and faces (to, c), (to, c, d) of its link), so those are the ones it touches; nothing
/// moves a vertex. The decisions are the same as trying every vertex, at less cost (issue 4).
struct DerefineSession {
    const Embedding* emb = nullptr;  ///< the mesh's listener when it is the embedding: its cell rules prune
    std::vector<Tet> star;
    StarCorners sc;
    std::vector<Edge> cand;
    std::vector<std::pair<double, Edge>> ranked;
    SmallMap slot;                     ///< vertex -> index into `pinned` (only vertices that were pinned once)
    std::vector<std::uint8_t> pinned;  ///< 1: its last try ended pinned, and no collapse touched it since
    std::size_t n_pinned = 0;          ///< entries of `pinned` that are 1

    explicit DerefineSession(const TetMesh& m) : emb(dynamic_cast<const Embedding*>(m.listener)) {}
    void set_pinned(std::uint32_t k, std::uint8_t p) {
        n_pinned += p;
        n_pinned -= pinned[k];
        pinned[k] = p;
    }
    /// Tries to remove v unless it is pinned and untouched; true when it was removed.
    bool try_remove(TetMesh& m, Vert v, ShiftStats& st) {
        std::uint32_t k = slot.find(v.v);
        if (k != NONE && pinned[k]) return ++st.derefine_skips, false;
        ++st.derefine_tries;
        const Attempt a = remove_refinement_vertex(m, emb, v, star, sc, cand, ranked);
        if (a == Attempt::pinned && k == NONE) {
            k = slot.insert(v.v, static_cast<std::uint32_t>(pinned.size()));
            pinned.push_back(0);
        }
        if (a != Attempt::removed) {
            if (k != NONE) set_pinned(k, a == Attempt::pinned ? 1 : 0);
            return false;
        }
        if (n_pinned > 0)  // a collapse touches star(v) before it: v, `to` and v's link
            for (const auto& ids : sc.ids)
                for (const Vert u : ids)
                    if (const std::uint32_t i = slot.find(u.v); i != NONE) set_pinned(i, 0);
        return true;
    }
};

/// derefine's passes within `session`.
void derefine_in(TetMesh& m, DirtyVerts& dirty, ShiftStats& st, DerefineSession& session) {
    DirtyVerts left;
    // a few passes: a removal can free a neighbour, but re-testing everything until nothing moves would
    // cost a pass per removed vertex in long chains
    int passes = 0;
    for (bool progress = true; progress && !dirty.empty() && passes < 2; ++passes) {
        progress = false;
        left.verts.clear();
        left.fails.clear();
        for (std::size_t i = dirty.size(); i-- > 0;) {  // newest first: the inverse order
            const Vert v = dirty.verts[i];
            if (!m.alive(v)) continue;
            if (session.try_remove(m, v, st)) {
                ++st.collapses;
                progress = true;
            } else {
                left.verts.push_back(v);
                left.fails.push_back(dirty.fails[i]);
            }
        }
        std::reverse(left.verts.begin(), left.verts.end());
        std::reverse(left.fails.begin(), left.fails.end());
        std::swap(dirty.verts, left.verts);  // not `retired`: it outlives the passes
        std::swap(dirty.fails, left.fails);
    }
}

}  // namespace

void derefine(TetMesh& m, DirtyVerts& dirty, ShiftStats& st) {
    DerefineSession session(m);
    derefine_in(m, dirty, st, session);
    // one failed call more for each survivor; the long-needed ones leave the list
    std::size_t k = 0;
    for (std::size_t i = 0; i < dirty.size(); ++i) {
        if (++dirty.fails[i] >= DirtyVerts::kMaxDerefineTries) {
            dirty.retired.push_back(dirty.verts[i]);
            continue;
        }
        dirty.verts[k] = dirty.verts[i];
        dirty.fails[k++] = dirty.fails[i];
    }
    dirty.verts.resize(k);
    dirty.fails.resize(k);
}

void derefine_listed(TetMesh& m, std::vector<Vert>& refined, ShiftStats& st, int max_passes) {
    std::sort(refined.begin(), refined.end());
    refined.erase(std::unique(refined.begin(), refined.end()), refined.end());
    DerefineSession session(m);  // nothing but these passes changes the mesh in between
    for (int pass = 0; pass < max_passes; ++pass) {
        DirtyVerts all;
        for (auto it = refined.rbegin(); it != refined.rend(); ++it)
            if (m.alive(*it)) all.push_back(*it);
        const std::uint64_t before = st.collapses;
        derefine_in(m, all, st, session);  // without derefine's try count: `all` is dropped
        if (st.collapses == before) break;
    }
}

void derefine_all(TetMesh& m, DirtyVerts& dirty, ShiftStats& st, int max_passes) {
    std::vector<Vert> all = std::move(dirty.retired);
    all.insert(all.end(), dirty.verts.begin(), dirty.verts.end());
    derefine_listed(m, all, st, max_passes);
    dirty = DirtyVerts{};
}

}  // namespace hexc
