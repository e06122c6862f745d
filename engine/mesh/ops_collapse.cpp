/// De-refinement: collapse_edge (from -> to), the inverse of the splits.
///
///   before: ring tets (from to c_i d_i) around e; every other tet of star(from) has `from` as a corner
///   after:  the ring tets are gone; for each, its outer neighbours across (from c d) and (to c d) are
///           glued; edges (from, c) merge into (to, c); every other tet of star(from) has `to` instead.
#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <Eigen/Dense>

#include "mesh/flood_set.hpp"
#include "mesh/ops.hpp"

namespace hexc {

using local::edge_of;

namespace {

/// Everything the decide and commit phases need, gathered once into scratch buffers.
struct CollapseGather {
    Vert a, b;               ///< from, to
    bool open = false;       ///< e is a boundary edge (its ring is open)
    std::uint32_t k = 0;     ///< ring size
};

bool ring_open(const TetMesh& m, const std::vector<RingTet>& ring) {
    return !m.tet_adj[4 * ring.front().t.v + ring.front().ld].valid();
}

/// Link vertex i of the ring: c_i, and for an open ring also d_{k-1} at i = k.
Vert ring_vert(const TetMesh& m, const std::vector<RingTet>& ring, std::uint32_t i) {
    return i < ring.size() ? m.vert(ring[i].t, ring[i].lc) : m.vert(ring.back().t, ring.back().ld);
}

/// True when some tet around edge x-y (an edge of tet t) contains vertex w, i.e. triangle (w x y) exists.
bool edge_has_apex(const TetMesh& m, Edge xy, Vert w) {
    auto& ring = m.scratch().nav_ring;
    m.edge_ring(xy, ring);
    for (const RingTet& r : ring)
        if (m.vert(r.t, r.lc) == w || m.vert(r.t, r.ld) == w) return true;
    return false;
}

/// True when some tet of star(v) has a corner in xs (a handful of vertices): a flood over star(v) that
/// compares only the one corner each newly reached tet adds, skips the face it entered by, and stops at
/// the first hit. Uses the scratch `hf_queue` (and `star_seen` for huge stars).
bool star_has_corner(const TetMesh& m, Vert v, const std::vector<Vert>& xs) {
    const Vert x0 = xs.front();
    auto hit = [&](Vert w) {
        if (w == x0) return true;
        for (std::size_t i = 1; i < xs.size(); ++i)
            if (xs[i] == w) return true;
        return false;
    };
    const Vert* tv = m.tet_vert.data();
    const HalfFace* ta = m.tet_adj.data();
    auto& queue = m.scratch().hf_queue;  // tet reached, as the half-face it was entered by
    queue.clear();
    FloodSet seen(m.scratch().star_seen);
    const HalfFace h0 = m.vert_hf[v.v];
    for (int i = 0; i < 4; ++i)
        if (hit(tv[4 * tet_of(h0).v + i])) return true;
    seen.insert(tet_of(h0).v);
    queue.push_back(h0);
    for (std::size_t i = 0; i < queue.size(); ++i) {
        const HalfFace in = queue[i];
        const std::uint32_t t = tet_of(in).v;
        const Vert* q = tv + 4 * t;
        const int lv = q[0] == v ? 0 : q[1] == v ? 1 : q[2] == v ? 2 : 3;
        const int entry = i == 0 ? -1 : lf_of(in);  // h0's own face holds v: its neighbour is not seen yet
        for (int lf = 0; lf < 4; ++lf) {
            if (lf == lv || lf == entry) continue;
            const HalfFace n = ta[4 * t + lf];
            if (!n.valid() || !seen.insert(tet_of(n).v)) continue;
            if (hit(tv[n.v])) return true;  // the corner of tet_of(n) opposite the shared face
            __builtin_prefetch(&ta[n.v & ~3u]);  // its adjacency, read when it leaves the queue
            queue.push_back(n);
        }
    }
    return false;
}

/// The decide phase. Fills scratch: ring, star (star(from) by a flood from the ring, ring tets first,
/// each with from's local index and the face it was reached across), verts2 (the link vertices in
/// ring order).
/// NB: it avoids star(b): after refinement `to` is usually an old vertex with a large star, `from` a
/// new one with a small star, and every test below can be phrased from star(from) plus O(1) lookups —
/// except adjacency of b to the few vertices of star(from) off the link, for which star(b) is flooded
/// only when such vertices exist.
Refusal decide(const TetMesh& m, Edge e, Vert from, CollapseGather& g) {
    if (!m.alive(e) || !m.alive(from)) return Refusal::dead_element;
    if (m.edge_v(e, 0) != from && m.edge_v(e, 1) != from) return Refusal::dead_element;
    auto& sc = m.scratch();
    g.a = from;
    g.b = m.edge_v(e, 0) == from ? m.edge_v(e, 1) : m.edge_v(e, 0);
    m.edge_ring(e, sc.ring);
    const auto& ring = sc.ring;
    g.k = static_cast<std::uint32_t>(ring.size());
    g.open = ring_open(m, ring);
    // NB: the ring is oriented for (edge_v0, edge_v1), which may be (b, a); the checks are symmetric.
    const bool a_first = m.edge_v(e, 0) == g.a;

    // Ghost triangles: a ring tet whose faces (a c d) and (b c d) are both on the boundary would vanish
    // with nothing left to glue.
    for (const RingTet& r : ring)
        if (!m.tet_adj[4 * r.t.v + r.la].valid() && !m.tet_adj[4 * r.t.v + r.lb].valid())
            return Refusal::link_condition;

    // star(a): a flood across faces containing a, seeded with the ring (the order collapse_edge's chart
    // transport visits). A boundary face met on the way makes a a boundary vertex.
    auto& star = sc.star;
    star.clear();
    FloodSet seen(sc.star_seen);
    for (const RingTet& r : ring) {
        seen.insert(r.t.v);
        star.push_back({r.t, NONE, a_first ? r.la : r.lb, 0});
    }
    bool a_boundary = false;
    for (std::size_t i = 0; i < star.size(); ++i) {
        const Tet t = star[i].t;
        const int la = star[i].lv;
        for (int lf = 0; lf < 4; ++lf) {
            if (lf == la) continue;
            const HalfFace n = m.tet_adj[4 * t.v + lf];
            if (!n.valid()) {
                a_boundary = true;
                continue;
            }
            if (!seen.insert(tet_of(n).v)) continue;
            // its adjacency is read when it leaves the queue; edges and charts if the collapse commits
            __builtin_prefetch(&m.tet_adj[4 * tet_of(n).v]);
            __builtin_prefetch(&m.tet_edge[6 * tet_of(n).v]);
            __builtin_prefetch(&m.tet_uvw[4 * tet_of(n).v]);
            const auto ln = static_cast<std::uint8_t>(m.local_vert(tet_of(n), g.a));
            star.push_back({tet_of(n), static_cast<std::uint32_t>(i), ln, static_cast<std::uint8_t>(lf)});
        }
    }

    const auto nl = g.k + (g.open ? 1u : 0u);
    auto& link = sc.verts2;  // the link vertices of e in ring order; position = index
    link.resize(nl);
    for (std::uint32_t i = 0; i < nl; ++i) link[i] = ring_vert(m, ring, i);
    auto link_pos = [&](Vert x) {
        const auto it = std::find(link.begin(), link.end(), x);
        return it == link.end() ? NONE : static_cast<std::uint32_t>(it - link.begin());
    };
    auto is_ring_edge = [&](std::uint32_t i, std::uint32_t j) {
        if (i > j) std::swap(i, j);
        if (j == i + 1) return true;
        return !g.open && i == 0 && j == nl - 1;
    };

    auto& off_link = sc.verts;  // vertices of star(a) that are neither a nor on lk(ab)
    off_link.clear();
    for (std::size_t si = g.k; si < star.size(); ++si) {  // the tets of star(a) off the ring
        const Tet t = star[si].t;
        const int la = star[si].lv;
        // Link condition, vertices: collect lk(a) \ lk(ab); checked against b below.
        std::array<Vert, 3> o{};
        std::array<int, 3> lo{};
        for (int i = 0, n = 0; i < 4; ++i)
            if (i != la) lo[n] = i, o[n++] = m.vert(t, i);
        std::array<std::uint32_t, 3> pos;
        for (int i = 0; i < 3; ++i) {
            pos[i] = link_pos(o[i]);
            if (pos[i] == NONE && std::find(off_link.begin(), off_link.end(), o[i]) == off_link.end())
                off_link.push_back(o[i]);
        }
        // Edges: a triangle (a x y) with x, y on the link but (x y) not a link edge must have no
        // partner (b x y).
        for (int i = 0; i < 3; ++i)
            for (int j = i + 1; j < 3; ++j)
                if (pos[i] != NONE && pos[j] != NONE && !is_ring_edge(pos[i], pos[j]) &&
                    edge_has_apex(m, m.edge(t, local::edge_of[lo[i]][lo[j]]), g.b))
                    return Refusal::link_condition;
        // Triangles: (a x y z) with x y z on the link must have no partner (b x y z); the partner would
        // be the neighbour across the face opposite a.
        if (pos[0] != NONE && pos[1] != NONE && pos[2] != NONE) {
            const HalfFace o3 = m.tet_adj[4 * t.v + la];
            if (o3.valid() && m.vert(tet_of(o3), lf_of(o3)) == g.b) return Refusal::link_condition;
        }
    }
    // A boundary `from` may only move along the boundary.
    if (a_boundary && !g.open) return Refusal::boundary_vertex;
    // Vertices: no vertex of lk(a) \ lk(ab) may be adjacent to b. Only these few need star(b), and
    // they are compared against each of its tets directly (no set of b's neighbours).
    if (!off_link.empty() && star_has_corner(m, g.b, off_link)) return Refusal::link_condition;
    if (g.open) {
        // Ghost edges: an inner link vertex x with boundary edges (a x) and (b x) would pinch the
        // boundary. Inner link vertices are c_1 .. c_{k-1}; ring tet i has (b, c_i) as an edge.
        for (std::uint32_t i = 1; i + 1 < nl; ++i) {
            const RingTet& r = ring[i];
            const int sa = a_first ? r.la : r.lb, sb = a_first ? r.lb : r.la;
            if (m.is_boundary(m.edge(r.t, local::edge_of[sa][r.lc])) &&
                m.is_boundary(m.edge(r.t, local::edge_of[sb][r.lc])))
                return Refusal::link_condition;
        }
    }

    // Geometry: every moved tet stays strictly positive.
    const Vec3& pb = m.pos(g.b);
    for (std::size_t si = g.k; si < star.size(); ++si) {
        const Tet t = star[si].t;
        std::array<const Vec3*, 4> c;
        for (int i = 0; i < 4; ++i) c[i] = &m.pos(m.vert(t, i));
        c[star[si].lv] = &pb;
        if (orient3d(*c[0], *c[1], *c[2], *c[3]) <= 0) return Refusal::degenerate_result;
    }
    if (m.listener && !m.listener->allow_collapse(m, e, g.a, g.b)) return Refusal::vetoed;
    return Refusal::none;
}

/// Rigid map taking the chart of tet s to the chart of its neighbour t across face lf of s: writes the
/// image of point `p` to `out`. Charts that agree on the face (the usual case) give p unchanged. Where
/// they differ, refuses (returns false) unless the face's area in s's chart is at least `min_shape` times
/// its longest edge squared: a rigid fit to a needle or cap face amplifies rounding without bound
/// (fuzz_mesh_ops found 2% of an edge length behind a face with singular values 0.4 and 6e-16).
bool transport(const TetMesh& m, Tet s, Tet t, int lf, const Vec3& p, double min_shape, Vec3& out) {
    std::array<Vec3, 3> P, Q;
    bool same = true;
    for (int i = 0; i < 3; ++i) {
        const int ls = local::face_vert[lf][i];
        P[i] = m.tet_uvw[4 * s.v + ls];
        Q[i] = m.tet_uvw[4 * t.v + m.local_vert(t, m.vert(s, ls))];
        same = same && P[i] == Q[i];
    }
    if (same) {
        out = p;
        return true;
    }
    Eigen::Matrix3d A, B;
    A.col(0) = P[1] - P[0];
    A.col(1) = P[2] - P[0];
    A.col(2) = A.col(0).cross(A.col(1));
    const double longest2 = std::max({A.col(0).squaredNorm(), A.col(1).squaredNorm(), (P[2] - P[1]).squaredNorm()});
    if (!(A.col(2).norm() >= min_shape * longest2)) return false;
    B.col(0) = Q[1] - Q[0];
    B.col(1) = Q[2] - Q[0];
    B.col(2) = B.col(0).cross(B.col(1));
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(A);
    out = lu.isInvertible() ? Vec3(Q[0] + B * lu.solve(p - P[0])) : Vec3(Q[0] + (p - P[0]));
    return true;
}

/// Chart coordinates of `to` in every tet of star(from) (scratch `star`, from decide), into scratch
/// `uvw` at the same positions. Tets are reached across faces containing `from`, starting at the ring
/// tets (which hold `to`). Fast path: decide's flood tree, which is exactly what the first pass below
/// would build when every transport along it succeeds (same seeds, same visiting order); otherwise
/// passes of decreasing face quality, where each tet takes the value carried across the best-shaped
/// face that reaches it (roughly), as fits across thin faces amplify the rounding in the corners'
/// charts; `star` is then reordered to that flood's order.
template <class SlotB>
void chart_of_to(const TetMesh& m, Vert from, const std::vector<RingTet>& ring, std::uint32_t k, SlotB slot_b) {
    auto& sc = m.scratch();
    auto& star = sc.star;
    auto& uvw = sc.uvw;
    uvw.resize(star.size());
    for (std::uint32_t i = 0; i < k; ++i) uvw[i] = m.tet_uvw[4 * ring[i].t.v + slot_b(ring[i])];
    constexpr double kMinShape[] = {1e-3, 1e-6, 0.0};
    std::size_t i = k;
    for (; i < star.size(); ++i) {
        const StarTet& s = star[i];
        if (!transport(m, star[s.parent].t, s.t, s.lf, uvw[s.parent], kMinShape[0], uvw[i])) break;
    }
    if (i == star.size()) return;
    auto& order = sc.tets;
    order.clear();
    uvw.resize(k);
    sc.tet_seen.begin();
    for (std::uint32_t j = 0; j < k; ++j) {
        sc.tet_seen.insert(ring[j].t.v);
        order.push_back(ring[j].t);
    }
    for (const double min_shape : kMinShape) {
        if (order.size() == star.size()) break;
        for (std::size_t qi = 0; qi < order.size(); ++qi) {
            const Tet s = order[qi];
            const int la = m.local_vert(s, from);
            for (int lf = 0; lf < 4; ++lf) {
                if (lf == la) continue;
                const HalfFace o = m.tet_adj[4 * s.v + lf];
                Vec3 x;
                if (!o.valid() || sc.tet_seen.contains(tet_of(o).v) ||
                    !transport(m, s, tet_of(o), lf, uvw[qi], min_shape, x))
                    continue;
                sc.tet_seen.insert(tet_of(o).v);
                order.push_back(tet_of(o));
                uvw.push_back(x);
            }
        }
    }
    // NB: star(from) of a manifold vertex is face-connected, so the flood reached every tet.
    assert(order.size() == star.size());
    for (std::size_t j = k; j < order.size(); ++j)
        star[j] = {order[j], NONE, static_cast<std::uint8_t>(m.local_vert(order[j], from)), 0};
}

/// Fills the delta of collapse_edge(e, a -> b) from the gathered ring and merges, before the commit
/// overwrites the ring (hf_glued is added by the commit as it glues).
void record_collapse(const TetMesh& m, Edge e, Vert a, Vert b, const std::vector<RingTet>& ring,
                     const std::vector<std::pair<Edge, Edge>>& merged, MeshDelta& d) {
    d.clear(MeshOp::collapse_edge);
    d.removed_vert = a;
    d.kept_vert = b;
    d.edge_merged.assign(merged.begin(), merged.end());
    const bool a_first = m.edge_v(e, 0) == a;
    d.ring_open = !m.tet_adj[4 * ring[0].t.v + ring[0].ld].valid();
    for (const RingTet& r : ring) {
        const int sa = a_first ? r.la : r.lb, sb = a_first ? r.lb : r.la;
        MeshDelta::RingRecord rec;
        rec.c = m.vert(r.t, r.lc);
        rec.d = m.vert(r.t, r.ld);
        rec.opp_c = hf(r.t, r.lc);
        rec.opp_d = hf(r.t, r.ld);
        rec.opp_from = hf(r.t, sa);
        rec.opp_to = hf(r.t, sb);
        rec.from_c = m.edge(r.t, edge_of[sa][r.lc]);
        rec.to_c = m.edge(r.t, edge_of[sb][r.lc]);
        rec.from_d = m.edge(r.t, edge_of[sa][r.ld]);
        rec.to_d = m.edge(r.t, edge_of[sb][r.ld]);
        rec.cd = m.edge(r.t, edge_of[r.lc][r.ld]);
        d.ring.push_back(rec);
        d.tets_freed.push_back(r.t);
    }
    d.edges_freed.push_back(e);
    for (const auto& [gone, kept] : merged) d.edges_freed.push_back(gone);
}

}  // namespace

Refusal can_collapse_edge(const TetMesh& m, Edge e, Vert from) {
    CollapseGather g;
    return decide(m, e, from, g);
}

CollapseEdgeResult collapse_edge(TetMesh& m, Edge e, Vert from, bool charts_positive) {
    CollapseEdgeResult res;
    CollapseGather g;
    if ((res.why = decide(m, e, from, g)) != Refusal::none) return res;
    auto& sc = m.scratch();
    const auto& ring = sc.ring;
    const Vert a = g.a, b = g.b;
    // Ring-local roles for (a, b): RingTet was built for (edge_v0, edge_v1).
    auto slot_a = [&](const RingTet& r) { return m.edge_v(e, 0) == a ? r.la : r.lb; };
    auto slot_b = [&](const RingTet& r) { return m.edge_v(e, 0) == a ? r.lb : r.la; };

    // gather: chart of b in every tet of star(a), carried across faces from the ring tets.
    chart_of_to(m, a, ring, g.k, slot_b);
    const auto& star = sc.star;
    const auto& uvw_b = sc.uvw;
    if (charts_positive)
        for (std::size_t i = g.k; i < star.size(); ++i) {
            Vec3 u[4];
            for (int c = 0; c < 4; ++c) u[c] = m.tet_uvw[4 * star[i].t.v + c];
            u[star[i].lv] = uvw_b[i];
            if (orient3d(u[0], u[1], u[2], u[3]) <= 0) return res.why = Refusal::chart_inverted, res;
        }
    // edge (a, c) -> edge (b, c) for every link vertex c
    auto& merged = sc.merged;  // (removed, kept); k or k + 1 entries, so lookups are linear
    merged.clear();
    auto kept_of = [&](Edge x) {
        for (const auto& [gone, kept] : merged)
            if (gone == x) return kept;
        return Edge{};
    };
    for (std::uint32_t i = 0; i < g.k; ++i) {
        const RingTet& r = ring[i];
        const int sa = slot_a(r), sb = slot_b(r);
        for (const int c : {int(r.lc), int(r.ld)}) {
            const Edge gone = m.edge(r.t, edge_of[sa][c]), kept = m.edge(r.t, edge_of[sb][c]);
            if (!kept_of(gone).valid()) merged.emplace_back(gone, kept);
        }
    }
    // commit: rewrite the moved tets (the ring tets come first in `star`)
    for (std::size_t i = g.k; i < star.size(); ++i) {
        const Tet t = star[i].t;
        const int la = star[i].lv;
        m.tet_vert[4 * t.v + la] = b;
        m.tet_uvw[4 * t.v + la] = uvw_b[i];
        for (int c = 0; c < 4; ++c) {
            if (c == la) continue;
            Edge& ed = m.tet_edge[6 * t.v + edge_of[la][c]];
            if (const Edge kept = kept_of(ed); kept.valid()) {
                ed = kept;
            } else {
                Vert* ev = &m.edge_vert[2 * ed.v];
                if (ev[0] == a) ev[0] = b;  // edges shared by several moved tets come here more than once
                else if (ev[1] == a) ev[1] = b;
            }
        }
    }
    // record the ring for listeners before it is overwritten (only while one listens)
    MeshDelta* d = m.listener ? &m.delta_for_commit() : nullptr;
    if (d) record_collapse(m, e, a, b, ring, merged, *d);
    // glue the outer neighbours of each ring tet, and re-anchor what pointed into the ring
    for (const RingTet& r : ring) {
        const int sa = slot_a(r), sb = slot_b(r);
        const HalfFace x = m.tet_adj[4 * r.t.v + sb];  // across (a c d): the moving side
        const HalfFace y = m.tet_adj[4 * r.t.v + sa];  // across (b c d): the stationary side
        if (x.valid()) m.tet_adj[x.v] = y;
        if (y.valid()) m.tet_adj[y.v] = x;
        if (d) d->hf_glued.emplace_back(y, x);
        const HalfFace anchor = y.valid() ? y : x;  // a face (b c d) of a surviving tet
        m.vert_hf[b.v] = anchor;
        m.vert_hf[m.vert(r.t, r.lc).v] = anchor;
        m.vert_hf[m.vert(r.t, r.ld).v] = anchor;
        m.edge_hf[m.edge(r.t, edge_of[sb][r.lc]).v] = anchor;
        m.edge_hf[m.edge(r.t, edge_of[sb][r.ld]).v] = anchor;
        m.edge_hf[m.edge(r.t, edge_of[r.lc][r.ld]).v] = anchor;
    }
    // free
    for (const RingTet& r : ring) m.free_tet(r.t);
    m.free_edge(e);
    for (const auto& [gone, kept] : merged) m.free_edge(gone);
    m.free_vert(a);
    res.to = b;
    if (d) m.listener->on_change(m, *d);
    return res;
}

CollapseEdgeResult remove_vertex(TetMesh& m, Vert v) {
    CollapseEdgeResult res;
    if (!m.alive(v)) {
        res.why = Refusal::dead_element;
        return res;
    }
    // Candidate edges first (collapse_edge reuses every scratch buffer but `edges`).
    auto& cand = m.scratch().edges;
    cand.clear();
    m.vert_star(v, m.scratch().nav);
    for (const Tet t : m.scratch().nav) {
        const int lv = m.local_vert(t, v);
        for (int c = 0; c < 4; ++c) {
            if (c == lv) continue;
            const Edge e = m.edge(t, edge_of[lv][c]);
            if (std::find(cand.begin(), cand.end(), e) == cand.end()) cand.push_back(e);
        }
    }
    res.why = Refusal::dead_element;
    for (std::size_t i = 0; i < cand.size(); ++i) {
        res = collapse_edge(m, cand[i], v);
        if (res.ok()) return res;
    }
    return res;
}

}  // namespace hexc
