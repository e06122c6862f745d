/// Refinement: split_tet (1:4), split_face (1:3 per side), split_edge (1:2 per ring tet).
/// Each child reuses or copies its parent's row and replaces one corner by the new vertex, so the
/// child's local numbering (and the outward orientation of its faces) is the parent's.
#include <cmath>

#include "mesh/ops.hpp"

namespace hexc {

using local::edge_face;
using local::edge_of;
using local::edge_vert;

const char* to_string(Refusal r) {
    switch (r) {
        case Refusal::none: return "none";
        case Refusal::dead_element: return "dead element";
        case Refusal::bad_parameter: return "bad parameter";
        case Refusal::degenerate_result: return "degenerate result";
        case Refusal::boundary_vertex: return "boundary vertex off a boundary edge";
        case Refusal::link_condition: return "link condition";
        case Refusal::vetoed: return "vetoed by listener";
    }
    return "?";
}

namespace {

/// The four corners of t as positions, with corner `slot` replaced by p.
bool child_positive(const TetMesh& m, Tet t, int slot, const Vec3& p) {
    std::array<const Vec3*, 4> c;
    for (int i = 0; i < 4; ++i) c[i] = &m.pos(m.vert(t, i));
    c[slot] = &p;
    return orient3d(*c[0], *c[1], *c[2], *c[3]) > 0;
}

void notify(TetMesh& m) {
    if (m.listener) m.listener->on_change(m, m.last_delta());
}

/// The delta to fill, or null when nobody listens (recording costs ~20 pushes per operation).
MeshDelta* recording(TetMesh& m, MeshOp op) {
    if (!m.listener) return nullptr;
    MeshDelta& d = m.delta_for_commit();
    d.clear(op);
    return &d;
}

/// Copies the rows of `src` (vertices, adjacency, edges, charts) into `dst`.
void copy_row(TetMesh& m, Tet dst, Tet src) {
    for (int i = 0; i < 4; ++i) {
        m.tet_vert[4 * dst.v + i] = m.tet_vert[4 * src.v + i];
        m.tet_adj[4 * dst.v + i] = m.tet_adj[4 * src.v + i];
        m.tet_uvw[4 * dst.v + i] = m.tet_uvw[4 * src.v + i];
    }
    for (int k = 0; k < 6; ++k) m.tet_edge[6 * dst.v + k] = m.tet_edge[6 * src.v + k];
}

/// Links half-faces a and b as opposite (either may be NONE for the boundary side).
void link(TetMesh& m, HalfFace a, HalfFace b) {
    if (a.valid()) m.tet_adj[a.v] = b;
    if (b.valid()) m.tet_adj[b.v] = a;
}

}  // namespace

// ---------------------------------------------------------------------------------------------------
// split_tet
//
//   before: t = (q0 q1 q2 q3)          after: child i = t with q_i replaced by v, i = 0..3
//   child i's face i is t's face i (outer); child i's face j (j != i) is shared with child j's face i.

Refusal can_split_tet(const TetMesh& m, Tet t, const Eigen::Vector4d& bary) {
    if (!m.alive(t)) return Refusal::dead_element;
    if (!bary.allFinite() || (bary.array() <= 0.0).any() || std::abs(bary.sum() - 1.0) > 1e-12)
        return Refusal::bad_parameter;
    Vec3 p = Vec3::Zero();
    for (int i = 0; i < 4; ++i) p += bary[i] * m.pos(m.vert(t, i));
    for (int i = 0; i < 4; ++i)
        if (!child_positive(m, t, i, p)) return Refusal::degenerate_result;
    return Refusal::none;
}

SplitTetResult split_tet(TetMesh& m, Tet t, const Eigen::Vector4d& bary) {
    SplitTetResult res;
    if ((res.why = can_split_tet(m, t, bary)) != Refusal::none) return res;
    // gather
    std::array<Vert, 4> q;
    std::array<HalfFace, 4> adj;
    std::array<Vec3, 4> uvw;
    std::array<Edge, 6> ed;
    Vec3 p = Vec3::Zero(), w = Vec3::Zero();
    for (int i = 0; i < 4; ++i) {
        q[i] = m.vert(t, i);
        adj[i] = m.tet_adj[4 * t.v + i];
        uvw[i] = m.tet_uvw[4 * t.v + i];
        p += bary[i] * m.pos(q[i]);
        w += bary[i] * uvw[i];
    }
    for (int k = 0; k < 6; ++k) ed[k] = m.edge(t, k);
    // commit
    MeshDelta* d = recording(m, MeshOp::split_tet);
    const Vert v = m.alloc_vert(p);
    if (d) d->new_vert = v;
    std::array<Tet, 4> c{t, m.alloc_tet(), m.alloc_tet(), m.alloc_tet()};
    std::array<Edge, 4> ev;
    for (int i = 0; i < 4; ++i) {
        ev[i] = m.alloc_edge(q[i], v);
        if (d) d->edge_fresh.push_back(ev[i]);
    }
    for (int i = 0; i < 4; ++i) {
        const Tet ci = c[i];
        for (int j = 0; j < 4; ++j) {
            m.tet_vert[4 * ci.v + j] = j == i ? v : q[j];
            m.tet_uvw[4 * ci.v + j] = j == i ? w : uvw[j];
        }
        for (int k = 0; k < 6; ++k) {
            const int x = edge_vert[k][0], y = edge_vert[k][1];
            m.tet_edge[6 * ci.v + k] = x == i ? ev[y] : y == i ? ev[x] : ed[k];
        }
        for (int j = 0; j < 4; ++j) {
            if (j == i) {
                link(m, hf(ci, i), adj[i]);
                if (d) d->hf_from.emplace_back(hf(ci, i), hf(t, i));
            } else {
                m.tet_adj[4 * ci.v + j] = hf(c[j], i);
                if (d) d->hf_fresh.push_back(hf(ci, j));
            }
        }
        if (d) d->tet_from.emplace_back(ci, t);
    }
    // anchors: every vertex and edge of t now has a child that contains it
    m.vert_hf[v.v] = hf(c[0], 1);
    for (int i = 0; i < 4; ++i) {
        const int j = (i + 1) & 3;
        m.vert_hf[q[i].v] = hf(c[j], j);  // child j keeps q_i (j != i); its face j avoids v only
        m.edge_hf[ev[i].v] = hf(c[j], edge_face[edge_of[i][j]][0]);
    }
    for (int k = 0; k < 6; ++k) {
        const int x = edge_vert[k][0], y = edge_vert[k][1];
        int j = 0;
        while (j == x || j == y) ++j;
        m.edge_hf[ed[k].v] = hf(c[j], edge_face[k][0]);
    }
    res.v = v;
    res.tets = c;
    notify(m);
    return res;
}

// ---------------------------------------------------------------------------------------------------
// split_face
//
//   before: face (f0 f1 f2) of h with apex tets t_0 = tet_of(h), t_1 = tet_of(opp(h)) (if any)
//   after:  per side s, child (s, j) = t_s with f_j replaced by v; its outer face (opposite v) is t_s's
//           old face opposite f_j, its face opposite the apex is sub-face j of the split face.

namespace {

struct FaceSide {
    Tet t;
    int apex;                  ///< local index of the apex (= local face of the split face)
    std::array<int, 3> slot;   ///< local index of face vertex j
};

int face_sides(const TetMesh& m, HalfFace h, std::array<FaceSide, 2>& side) {
    const auto fv = m.hf_verts(h);
    const HalfFace o = m.opp(h);
    const int n = o.valid() ? 2 : 1;
    const HalfFace hs[2] = {h, o};
    for (int s = 0; s < n; ++s) {
        side[s].t = tet_of(hs[s]);
        side[s].apex = lf_of(hs[s]);
        for (int j = 0; j < 3; ++j) side[s].slot[j] = m.local_vert(side[s].t, fv[j]);
    }
    return n;
}

}  // namespace

Refusal can_split_face(const TetMesh& m, HalfFace h, const Eigen::Vector3d& bary) {
    if (!h.valid() || !m.alive(tet_of(h))) return Refusal::dead_element;
    if (!bary.allFinite() || (bary.array() <= 0.0).any() || std::abs(bary.sum() - 1.0) > 1e-12)
        return Refusal::bad_parameter;
    const auto fv = m.hf_verts(h);
    Vec3 p = Vec3::Zero();
    for (int j = 0; j < 3; ++j) p += bary[j] * m.pos(fv[j]);
    std::array<FaceSide, 2> side;
    const int n = face_sides(m, h, side);
    for (int s = 0; s < n; ++s)
        for (int j = 0; j < 3; ++j)
            if (!child_positive(m, side[s].t, side[s].slot[j], p)) return Refusal::degenerate_result;
    return Refusal::none;
}

SplitFaceResult split_face(TetMesh& m, HalfFace h, const Eigen::Vector3d& bary) {
    SplitFaceResult res;
    if ((res.why = can_split_face(m, h, bary)) != Refusal::none) return res;
    // gather
    const auto fv = m.hf_verts(h);
    std::array<FaceSide, 2> side;
    const int n = face_sides(m, h, side);
    Vec3 p = Vec3::Zero();
    for (int j = 0; j < 3; ++j) p += bary[j] * m.pos(fv[j]);
    std::array<std::array<HalfFace, 4>, 2> adj;
    std::array<std::array<Edge, 6>, 2> ed;
    std::array<Vec3, 2> w;
    for (int s = 0; s < n; ++s) {
        const Tet t = side[s].t;
        w[s] = Vec3::Zero();
        for (int j = 0; j < 3; ++j) w[s] += bary[j] * m.tet_uvw[4 * t.v + side[s].slot[j]];
        for (int i = 0; i < 4; ++i) adj[s][i] = m.tet_adj[4 * t.v + i];
        for (int k = 0; k < 6; ++k) ed[s][k] = m.edge(t, k);
    }
    // commit
    MeshDelta* d = recording(m, MeshOp::split_face);
    const Vert v = m.alloc_vert(p);
    if (d) d->new_vert = v;
    std::array<Edge, 3> ef;  // (f_j, v)
    for (int j = 0; j < 3; ++j) {
        ef[j] = m.alloc_edge(fv[j], v);
        if (d) d->edge_fresh.push_back(ef[j]);
    }
    std::array<Edge, 2> ea;  // (apex_s, v)
    std::array<std::array<Tet, 3>, 2> c;
    for (int s = 0; s < n; ++s) {
        const Tet t = side[s].t;
        ea[s] = m.alloc_edge(m.vert(t, side[s].apex), v);
        if (d) d->edge_fresh.push_back(ea[s]);
        c[s] = {t, m.alloc_tet(), m.alloc_tet()};
        for (int j = 1; j < 3; ++j) copy_row(m, c[s][j], t);
    }
    for (int s = 0; s < n; ++s) {
        const FaceSide& fs = side[s];
        for (int j = 0; j < 3; ++j) {
            const Tet cj = c[s][j];
            const int r = fs.slot[j];  // replaced slot
            m.tet_vert[4 * cj.v + r] = v;
            m.tet_uvw[4 * cj.v + r] = w[s];
            for (int k = 0; k < 6; ++k) {
                const int x = edge_vert[k][0], y = edge_vert[k][1];
                if (x != r && y != r) {
                    m.tet_edge[6 * cj.v + k] = ed[s][k];
                    continue;
                }
                const int o = x == r ? y : x;
                int jo = 0;
                while (jo < 3 && fs.slot[jo] != o) ++jo;
                m.tet_edge[6 * cj.v + k] = jo == 3 ? ea[s] : ef[jo];
            }
            // outer face: the parent's face opposite f_j
            link(m, hf(cj, r), adj[s][r]);
            if (d) d->hf_from.emplace_back(hf(cj, r), hf(fs.t, r));
            // sub-face j of the split face, glued to the other side's child j
            m.tet_adj[4 * cj.v + fs.apex] = n == 2 ? hf(c[1 - s][j], side[1 - s].apex) : HalfFace{};
            if (d) d->hf_from.emplace_back(hf(cj, fs.apex), hf(fs.t, fs.apex));
            // interior faces towards the siblings
            for (int jj = 0; jj < 3; ++jj) {
                if (jj == j) continue;
                m.tet_adj[4 * cj.v + fs.slot[jj]] = hf(c[s][jj], r);
                if (d) d->hf_fresh.push_back(hf(cj, fs.slot[jj]));
            }
            if (d) d->tet_from.emplace_back(cj, fs.t);
        }
    }
    // anchors
    const FaceSide& f0 = side[0];
    m.vert_hf[v.v] = hf(c[0][0], f0.apex);
    for (int j = 0; j < 3; ++j) {
        const int jn = (j + 1) % 3, jt = (j + 2) % 3;
        m.vert_hf[fv[j].v] = hf(c[0][jn], f0.apex);
        m.edge_hf[ef[j].v] = hf(c[0][jn], f0.apex);
        m.edge_hf[ed[0][edge_of[f0.slot[jn]][f0.slot[jt]]].v] = hf(c[0][j], f0.apex);  // face edge (f_jn, f_jt)
    }
    for (int s = 0; s < n; ++s) {
        const FaceSide& fs = side[s];
        m.vert_hf[m.vert(fs.t, fs.apex).v] = hf(c[s][0], fs.slot[0]);
        m.edge_hf[ea[s].v] = hf(c[s][0], fs.slot[1]);
        for (int j = 0; j < 3; ++j) {
            const int jn = (j + 1) % 3;
            m.edge_hf[ed[s][edge_of[fs.apex][fs.slot[j]]].v] = hf(c[s][jn], fs.slot[jn]);  // apex edge (apex, f_j)
        }
    }
    res.v = v;
    res.n_tets = 3 * n;
    for (int s = 0; s < n; ++s)
        for (int j = 0; j < 3; ++j) res.tets[3 * s + j] = c[s][j];
    notify(m);
    return res;
}

// ---------------------------------------------------------------------------------------------------
// split_edge
//
//   before: ring tets t_i = (a b c_i d_i), i = 0..k-1          after: t_i = (a v c_i d_i)  (same id)
//                                                                    n_i = (v b c_i d_i)  (new id)
//   t_i keeps its faces towards the ring neighbours (t_{i±1} keep their ids too); n_i's ring faces are
//   glued to n_{i±1}; t_i's face opposite a (now v c d) and n_i's face opposite b are the new interior
//   face; n_i inherits t_i's old face opposite a.

Refusal can_split_edge(const TetMesh& m, Edge e, double s) {
    if (!m.alive(e)) return Refusal::dead_element;
    if (!std::isfinite(s) || s <= 0.0 || s >= 1.0) return Refusal::bad_parameter;
    const Vec3 p = (1.0 - s) * m.pos(m.edge_v(e, 0)) + s * m.pos(m.edge_v(e, 1));
    auto& ring = m.scratch().ring;
    m.edge_ring(e, ring);
    for (const RingTet& r : ring)
        if (!child_positive(m, r.t, r.lb, p) || !child_positive(m, r.t, r.la, p)) return Refusal::degenerate_result;
    return Refusal::none;
}

SplitEdgeResult split_edge(TetMesh& m, Edge e, double s) {
    SplitEdgeResult res;
    if ((res.why = can_split_edge(m, e, s)) != Refusal::none) return res;
    auto& sc = m.scratch();
    const auto& ring = sc.ring;  // filled by can_split_edge
    const auto k = static_cast<std::uint32_t>(ring.size());
    const bool open = !m.tet_adj[4 * ring.front().t.v + ring.front().ld].valid();
    const Vert a = m.edge_v(e, 0), b = m.edge_v(e, 1);
    const Vec3 p = (1.0 - s) * m.pos(a) + s * m.pos(b);
    // commit
    MeshDelta* d = recording(m, MeshOp::split_edge);
    const Vert v = m.alloc_vert(p);
    if (d) d->new_vert = v;
    const Edge upper = m.alloc_edge(v, b);
    m.edge_vert[2 * e.v + 1] = v;
    if (d) d->edge_from.emplace_back(e, e);
    if (d) d->edge_from.emplace_back(upper, e);
    // link edges (v, c_i), plus (v, d_{k-1}) on an open ring
    auto& link_edge = sc.link_edges;
    link_edge.clear();
    for (std::uint32_t i = 0; i < k + (open ? 1 : 0); ++i) {
        const Vert c = i < k ? m.vert(ring[i].t, ring[i].lc) : m.vert(ring[k - 1].t, ring[k - 1].ld);
        const Edge le = m.alloc_edge(v, c);
        if (d) d->edge_fresh.push_back(le);
        link_edge.push_back(le);
    }
    auto le_c = [&](std::uint32_t i) { return link_edge[i]; };
    auto le_d = [&](std::uint32_t i) { return link_edge[open ? i + 1 : (i + 1) % k]; };
    auto& nb = sc.tets;
    nb.clear();
    for (std::uint32_t i = 0; i < k; ++i) nb.push_back(m.alloc_tet());
    for (std::uint32_t i = 0; i < k; ++i) {
        const RingTet& r = ring[i];
        const Tet t = r.t, n = nb[i];
        copy_row(m, n, t);
        const Vec3 w = (1.0 - s) * m.tet_uvw[4 * t.v + r.la] + s * m.tet_uvw[4 * t.v + r.lb];
        // n_i = (v b c d)
        m.tet_vert[4 * n.v + r.la] = v;
        m.tet_uvw[4 * n.v + r.la] = w;
        m.tet_edge[6 * n.v + edge_of[r.la][r.lb]] = upper;
        m.tet_edge[6 * n.v + edge_of[r.la][r.lc]] = le_c(i);
        m.tet_edge[6 * n.v + edge_of[r.la][r.ld]] = le_d(i);
        link(m, hf(n, r.la), m.tet_adj[4 * t.v + r.la]);
        m.tet_adj[4 * n.v + r.lb] = hf(t, r.la);
        for (const int f : {int(r.lc), int(r.ld)}) {
            const HalfFace o = m.tet_adj[4 * t.v + f];
            if (!o.valid()) continue;  // boundary: stays NONE (copied)
            const std::uint32_t j = f == r.lc ? (i + 1) % k : (i + k - 1) % k;
            m.tet_adj[4 * n.v + f] = hf(nb[j], lf_of(o));
        }
        if (d) d->hf_from.emplace_back(hf(n, r.la), hf(t, r.la));
        if (d) d->hf_from.emplace_back(hf(n, r.lc), hf(t, r.lc));
        if (d) d->hf_from.emplace_back(hf(n, r.ld), hf(t, r.ld));
        if (d) d->hf_from.emplace_back(hf(t, r.lc), hf(t, r.lc));
        if (d) d->hf_from.emplace_back(hf(t, r.ld), hf(t, r.ld));
        if (d) d->hf_fresh.push_back(hf(n, r.lb));
        if (d) d->hf_fresh.push_back(hf(t, r.la));
        if (d) d->tet_from.emplace_back(t, t);
        if (d) d->tet_from.emplace_back(n, t);
        // t_i = (a v c d)
        m.tet_vert[4 * t.v + r.lb] = v;
        m.tet_uvw[4 * t.v + r.lb] = w;
        m.tet_edge[6 * t.v + edge_of[r.lb][r.lc]] = le_c(i);
        m.tet_edge[6 * t.v + edge_of[r.lb][r.ld]] = le_d(i);
        m.tet_adj[4 * t.v + r.la] = hf(n, r.lb);
        // anchors of the edges that left t_i: (b, c) and (b, d) now live in n_i
        m.edge_hf[m.tet_edge[6 * n.v + edge_of[r.lb][r.lc]].v] = hf(n, r.la);
        m.edge_hf[m.tet_edge[6 * n.v + edge_of[r.lb][r.ld]].v] = hf(n, r.la);
        m.edge_hf[le_c(i).v] = hf(t, r.la);
        if (open && i == k - 1) m.edge_hf[le_d(i).v] = hf(t, r.la);
    }
    const RingTet& r0 = ring[0];
    m.vert_hf[v.v] = hf(r0.t, r0.la);
    m.vert_hf[b.v] = hf(nb[0], r0.la);
    m.edge_hf[upper.v] = hf(nb[0], r0.lc);
    m.edge_hf[e.v] = hf(r0.t, r0.lc);
    res.v = v;
    res.upper = upper;
    res.new_tets = std::span<const Tet>(nb.data(), nb.size());
    notify(m);
    return res;
}

}  // namespace hexc
