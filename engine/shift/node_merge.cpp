// NODEMERGE: a node moved along its arc's end edge by collapsing that edge in the tet mesh, where the
// collapse keeps the embedding valid without any refinement (see shift.hpp).
#include <algorithm>
#include <cmath>

#include "mesh/ops.hpp"
#include "shift/detail.hpp"
#include "shift/shift.hpp"

namespace hexc {

using local::edge_of;
using shift_detail::star_quality;
using shift_detail::StarCorners;

namespace {

/// The arcs, patches and blocks whose images touch vertex x, each sorted and unique.
struct CellsAt {
    std::vector<std::uint32_t> arcs, patches, blocks;
    void gather(const TetMesh& m, const Embedding& emb, const std::vector<Tet>& star, Vert x) {
        arcs.clear(), patches.clear(), blocks.clear();
        for (const Tet t : star) {
            const int lx = m.local_vert(t, x);
            if (emb.block_of(t).valid()) blocks.push_back(emb.block_of(t).v);
            for (int i = 0; i < 4; ++i) {
                if (i == lx) continue;
                if (const Arc a = emb.arc_of(m.edge(t, edge_of[lx][i])); a.valid()) arcs.push_back(a.v);
                if (const Patch p = emb.patch_of(hf(t, i)); p.valid()) patches.push_back(p.v);  // face i holds x
            }
        }
        for (auto* v : {&arcs, &patches, &blocks}) {
            std::sort(v->begin(), v->end());
            v->erase(std::unique(v->begin(), v->end()), v->end());
        }
    }
};

/// Whether every element of the sorted sets a ∩ b is in the sorted set `at_e`.
bool common_within(const std::vector<std::uint32_t>& a, const std::vector<std::uint32_t>& b,
                   const std::vector<std::uint32_t>& at_e) {
    std::vector<std::uint32_t> both;
    std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(both));
    return std::includes(at_e.begin(), at_e.end(), both.begin(), both.end());
}

/// Whether every boundary face and every feature-patch face at v that survives the collapse of (v, w)
/// (those without w) has w in its plane up to a relative 1e-10: the domain's surface and the feature
/// surfaces then keep their shape when v moves onto w.
bool kept_faces_stay_flat(const TetMesh& m, const Embedding& emb, const std::vector<Tet>& star, Vert v, Vert w) {
    const Complex& cx = emb.complex();
    const Vec3 pv = m.pos(v), pw = m.pos(w);
    for (const Tet t : star) {
        const int lv = m.local_vert(t, v), lw = m.local_vert(t, w);
        for (int lf = 0; lf < 4; ++lf) {
            if (lf == lv || (lw >= 0 && lf != lw)) continue;  // faces through w vanish
            const HalfFace h = hf(t, lf);
            const Patch p = emb.patch_of(h);
            if (m.opp(h).valid() && !(p.valid() && (cx.patch_flags[p.v] & flag_feature))) continue;
            Vec3 q[2];
            int k = 0;
            for (int i = 0; i < 4; ++i)
                if (i != lf && i != lv) q[k++] = m.pos(m.vert(t, i));
            const Vec3 a = q[0] - pv, b = q[1] - pv, c = pw - pv;
            if (std::abs(a.cross(b).dot(c)) > 1e-10 * a.norm() * b.norm() * c.norm()) return false;
        }
    }
    return true;
}

}  // namespace

ShiftRefusal node_merge(TetMesh& m, Embedding& emb, Node n, Edge e, ShiftStats& st) {
    const Complex& cx = emb.complex();
    if (!n.valid() || n.v >= cx.n_nodes() || !m.alive(e)) return ShiftRefusal::bad_id;
    const Vert v = emb.node_vert(n);
    if (!v.valid() || (m.edge_v(e, 0) != v && m.edge_v(e, 1) != v)) return ShiftRefusal::not_incident;
    const Vert w = m.edge_v(e, 0) == v ? m.edge_v(e, 1) : m.edge_v(e, 0);
    const Arc a0 = emb.arc_of(e);
    if (!a0.valid()) return ShiftRefusal::not_supported;
    if (cx.arc_node[a0.v][0] == cx.arc_node[a0.v][1]) return ShiftRefusal::not_supported;  // a loop
    const int end0 = cx.arc_node[a0.v][0] == n ? 0 : cx.arc_node[a0.v][1] == n ? 1 : -1;
    if (end0 < 0 || (end0 == 0 ? emb.arc_first(a0) : emb.arc_last(a0)) != e) return ShiftRefusal::not_incident;
    // onto: the arc's last edge, w holds its other node, and the two nodes merge there
    const Node other = emb.node_of(w);
    const bool onto = other.valid();
    if (onto && cx.arc_node[a0.v][1 - end0] != other) return ShiftRefusal::not_supported;
    // the collapse moves v onto w: the domain and the features must keep their shape, so curves that are
    // kept (features, singularities, critical links) never move, and every boundary or feature-surface
    // face at v must stay in its plane (w in it, up to rounding: the shape changes by < 1e-10 relative)
    constexpr std::uint8_t kCurve = flag_feature | flag_singular | flag_critical;
    if (cx.node_flags[n.v] & kCurve) return ShiftRefusal::fixed_cell;
    if (cx.arc_flags[a0.v] & kCurve) return ShiftRefusal::fixed_cell;
    std::vector<Tet> star_v, star_w;
    m.vert_star(v, star_v);
    m.vert_star(w, star_w);
    CellsAt at_v, at_w, at_e;
    at_v.gather(m, emb, star_v, v);
    for (const std::uint32_t a : at_v.arcs)
        if (cx.arc_flags[a] & kCurve) return ShiftRefusal::fixed_cell;
    for (const std::uint32_t p : at_v.patches)
        if (cx.patch_flags[p] & flag_singular) return ShiftRefusal::fixed_cell;  // critical ones: flatness below
    if (!kept_faces_stay_flat(m, emb, star_v, v, w)) return ShiftRefusal::fixed_cell;
    // no pinch: a cell whose closure holds both v and w must contain e (else v and w merge inside it
    // without an edge between them); the cells at e are a0, the patches of faces at e, the blocks of its ring
    at_w.gather(m, emb, star_w, w);
    at_e.arcs.assign(1, a0.v);
    for (const Tet t : star_v) {
        const int lv = m.local_vert(t, v), lw = m.local_vert(t, w);
        if (lw < 0) continue;
        if (emb.block_of(t).valid()) at_e.blocks.push_back(emb.block_of(t).v);
        for (int i = 0; i < 4; ++i)
            if (i != lv && i != lw && emb.patch_of(hf(t, i)).valid()) at_e.patches.push_back(emb.patch_of(hf(t, i)).v);
    }
    for (auto* s : {&at_e.patches, &at_e.blocks}) {
        std::sort(s->begin(), s->end());
        s->erase(std::unique(s->begin(), s->end()), s->end());
    }
    if (!common_within(at_v.arcs, at_w.arcs, at_e.arcs) || !common_within(at_v.patches, at_w.patches, at_e.patches) ||
        !common_within(at_v.blocks, at_w.blocks, at_e.blocks))
        return ShiftRefusal::overlap;
    // no sliver: the star after the move no worse than min(now, the de-refinement's floor)
    StarCorners sc;
    sc.gather(m, star_v, v);
    const double floor_q = std::min(star_quality(m, sc, Vert{}), 1e-2) / 4;
    if (star_quality(m, sc, w, floor_q) < floor_q) return ShiftRefusal::overlap;

    // the node goes to w first, so the collapse's anchor repairs find n's arcs in star(w)
    if (onto) {
        emb.tags().vert[v.v] = NONE;
        emb.set_node_vert(n, w);
    } else {
        emb.move_node(n, w);
    }
    emb.permit_node_merge(e, v);
    const CollapseEdgeResult r = collapse_edge(m, e, v);
    emb.clear_node_merge();
    if (!r.ok()) {
        emb.move_node(n, v);  // w's tag: cleared if it was n's, else (onto) the other node's stays
        return ShiftRefusal::overlap;
    }
    if (onto) {
        emb.set_arc_ends(a0, Edge{}, Edge{});
        emb.set_node_vert(n, Vert{});  // the connectivity update merges n into `other`
    } else {
        emb.refresh_arc_ends(m, a0);
    }
    ++st.node_merges;
    return ShiftRefusal::none;
}

}  // namespace hexc
