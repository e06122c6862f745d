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

/// The decide phase. Fills scratch: ring, star_a, map_a (link vertex -> ring position).
/// NB: it avoids star(b): after refinement `to` is usually an old vertex with a large star, `from` a
/// new one with a small star, and every test below can be phrased from star(from) plus O(1) lookups —
/// except adjacency of b to the few vertices of star(from) off the link, for which star(b) is built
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
    m.vert_star(g.a, sc.star_a);
    // NB: the ring is oriented for (edge_v0, edge_v1), which may be (b, a); the checks are symmetric.
    const auto nl = g.k + (g.open ? 1u : 0u);
    auto& link = sc.map_a;  // link vertex -> position in the ring's vertex sequence
    link.clear();
    for (std::uint32_t i = 0; i < nl; ++i) link.insert(ring_vert(m, ring, i).v, i);
    auto is_ring_edge = [&](std::uint32_t i, std::uint32_t j) {
        if (i > j) std::swap(i, j);
        if (j == i + 1) return true;
        return !g.open && i == 0 && j == nl - 1;
    };

    // Ghost triangles: a ring tet whose faces (a c d) and (b c d) are both on the boundary would vanish
    // with nothing left to glue.
    for (const RingTet& r : ring)
        if (!m.tet_adj[4 * r.t.v + r.la].valid() && !m.tet_adj[4 * r.t.v + r.lb].valid())
            return Refusal::link_condition;

    auto& off_link = sc.verts;  // vertices of star(a) that are neither a nor on lk(ab)
    off_link.clear();
    sc.vert_seen.begin();
    bool a_boundary = false;
    for (const Tet t : sc.star_a) {
        const int la = m.local_vert(t, g.a);
        for (int lf = 0; lf < 4; ++lf)
            if (lf != la && !m.tet_adj[4 * t.v + lf].valid()) a_boundary = true;
        if (m.local_vert(t, g.b) >= 0) continue;  // ring tet
        // Link condition, vertices: collect lk(a) \ lk(ab); checked against b below.
        std::array<Vert, 3> o{};
        std::array<int, 3> lo{};
        for (int i = 0, n = 0; i < 4; ++i)
            if (i != la) lo[n] = i, o[n++] = m.vert(t, i);
        std::array<std::uint32_t, 3> pos;
        for (int i = 0; i < 3; ++i) {
            pos[i] = link.find(o[i].v);
            if (pos[i] == NONE && sc.vert_seen.insert(o[i].v)) off_link.push_back(o[i]);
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
    if (!off_link.empty()) {
        auto& star_b = sc.star_b;
        m.vert_star(g.b, star_b);
        for (const Tet t : star_b)
            for (const Vert x : off_link)
                if (m.local_vert(t, x) >= 0) return Refusal::link_condition;
    }
    if (g.open) {
        // Ghost edges: an inner link vertex x with boundary edges (a x) and (b x) would pinch the
        // boundary. Inner link vertices are c_1 .. c_{k-1}; ring tet i has (b, c_i) as an edge.
        for (std::uint32_t i = 1; i + 1 < nl; ++i) {
            const RingTet& r = ring[i];
            const int sa = m.edge_v(e, 0) == g.a ? r.la : r.lb, sb = m.edge_v(e, 0) == g.a ? r.lb : r.la;
            if (m.is_boundary(m.edge(r.t, local::edge_of[sa][r.lc])) &&
                m.is_boundary(m.edge(r.t, local::edge_of[sb][r.lc])))
                return Refusal::link_condition;
        }
    }

    // Geometry: every moved tet stays strictly positive.
    const Vec3& pb = m.pos(g.b);
    for (const Tet t : sc.star_a) {
        if (m.local_vert(t, g.b) >= 0) continue;
        std::array<const Vec3*, 4> c;
        for (int i = 0; i < 4; ++i) c[i] = &m.pos(m.vert(t, i));
        c[m.local_vert(t, g.a)] = &pb;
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

}  // namespace

Refusal can_collapse_edge(const TetMesh& m, Edge e, Vert from) {
    CollapseGather g;
    return decide(m, e, from, g);
}

CollapseEdgeResult collapse_edge(TetMesh& m, Edge e, Vert from) {
    CollapseEdgeResult res;
    CollapseGather g;
    if ((res.why = decide(m, e, from, g)) != Refusal::none) return res;
    auto& sc = m.scratch();
    const auto& ring = sc.ring;
    const Vert a = g.a, b = g.b;
    // Ring-local roles for (a, b): RingTet was built for (edge_v0, edge_v1).
    auto slot_a = [&](const RingTet& r) { return m.edge_v(e, 0) == a ? r.la : r.lb; };
    auto slot_b = [&](const RingTet& r) { return m.edge_v(e, 0) == a ? r.lb : r.la; };

    // gather: chart of b in every tet of star(a), by a flood from the ring across faces containing a.
    // The flood order replaces star_a: tets in `order`, their value in `uvw_b` at the same position.
    auto& order = sc.tets;
    auto& uvw_b = sc.uvw;
    order.clear();
    uvw_b.clear();
    sc.tet_seen.begin();
    for (const RingTet& r : ring) {
        sc.tet_seen.insert(r.t.v);
        order.push_back(r.t);
        uvw_b.push_back(m.tet_uvw[4 * r.t.v + slot_b(r)]);
    }
    // Passes of decreasing face quality: each tet takes the value carried across the best-shaped face
    // that reaches it (roughly), as fits across thin faces amplify the rounding in the corners' charts.
    for (const double min_shape : {1e-3, 1e-6, 0.0}) {
        if (order.size() == sc.star_a.size()) break;
        for (std::size_t qi = 0; qi < order.size(); ++qi) {
            const Tet s = order[qi];
            const int la = m.local_vert(s, a);
            for (int lf = 0; lf < 4; ++lf) {
                if (lf == la) continue;
                const HalfFace o = m.tet_adj[4 * s.v + lf];
                Vec3 x;
                if (!o.valid() || sc.tet_seen.contains(tet_of(o).v) ||
                    !transport(m, s, tet_of(o), lf, uvw_b[qi], min_shape, x))
                    continue;
                sc.tet_seen.insert(tet_of(o).v);
                order.push_back(tet_of(o));
                uvw_b.push_back(x);
            }
        }
    }
    // NB: star(a) of a manifold vertex is face-connected, so the flood reached every tet.
    assert(order.size() == sc.star_a.size());
    // edge (a, c) -> edge (b, c) for every link vertex c
    auto& merge = sc.map_a;  // reuse: removed edge id -> kept edge id
    merge.clear();
    MeshDelta& d = m.delta_for_commit();
    d.clear(MeshOp::collapse_edge);
    d.removed_vert = a;
    d.kept_vert = b;
    for (std::uint32_t i = 0; i < g.k; ++i) {
        const RingTet& r = ring[i];
        const int sa = slot_a(r), sb = slot_b(r);
        for (const int c : {int(r.lc), int(r.ld)}) {
            const Edge gone = m.edge(r.t, edge_of[sa][c]), kept = m.edge(r.t, edge_of[sb][c]);
            if (merge.find(gone.v) == NONE) {
                merge.insert(gone.v, kept.v);
                d.edge_merged.emplace_back(gone, kept);
            }
        }
    }
    // commit: rewrite the moved tets (the ring tets come first in `order`)
    for (std::uint32_t i = g.k; i < order.size(); ++i) {
        const Tet t = order[i];
        const int la = m.local_vert(t, a);
        m.tet_vert[4 * t.v + la] = b;
        m.tet_uvw[4 * t.v + la] = uvw_b[i];
        for (int c = 0; c < 4; ++c) {
            if (c == la) continue;
            Edge& ed = m.tet_edge[6 * t.v + edge_of[la][c]];
            const std::uint32_t kept = merge.find(ed.v);
            if (kept != NONE) {
                ed = Edge{kept};
            } else {
                for (int i = 0; i < 2; ++i)
                    if (m.edge_vert[2 * ed.v + i] == a) m.edge_vert[2 * ed.v + i] = b;
            }
        }
    }
    // record the ring for listeners before it is overwritten
    d.ring_open = !m.tet_adj[4 * ring[0].t.v + ring[0].ld].valid();
    for (const RingTet& r : ring) {
        const int sa = slot_a(r), sb = slot_b(r);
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
    }
    // glue the outer neighbours of each ring tet, and re-anchor what pointed into the ring
    for (const RingTet& r : ring) {
        const int sa = slot_a(r), sb = slot_b(r);
        const HalfFace x = m.tet_adj[4 * r.t.v + sb];  // across (a c d): the moving side
        const HalfFace y = m.tet_adj[4 * r.t.v + sa];  // across (b c d): the stationary side
        if (x.valid()) m.tet_adj[x.v] = y;
        if (y.valid()) m.tet_adj[y.v] = x;
        d.hf_glued.emplace_back(y, x);
        const HalfFace anchor = y.valid() ? y : x;  // a face (b c d) of a surviving tet
        m.vert_hf[b.v] = anchor;
        m.vert_hf[m.vert(r.t, r.lc).v] = anchor;
        m.vert_hf[m.vert(r.t, r.ld).v] = anchor;
        m.edge_hf[m.edge(r.t, edge_of[sb][r.lc]).v] = anchor;
        m.edge_hf[m.edge(r.t, edge_of[sb][r.ld]).v] = anchor;
        m.edge_hf[m.edge(r.t, edge_of[r.lc][r.ld]).v] = anchor;
    }
    // free
    for (const RingTet& r : ring) {
        d.tets_freed.push_back(r.t);
        m.free_tet(r.t);
    }
    d.edges_freed.push_back(e);
    m.free_edge(e);
    for (const auto& [gone, kept] : d.edge_merged) {
        d.edges_freed.push_back(gone);
        m.free_edge(gone);
    }
    m.free_vert(a);
    res.to = b;
    if (m.listener) m.listener->on_change(m, d);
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
