/// Refinement: split_tet (1:4), split_face (1:3 per side), split_edge (1:2 per ring tet).
/// Each child reuses or copies its parent's row and replaces one corner by the new vertex, so the
/// child's local numbering (and the outward orientation of its faces) is the parent's.
#include <algorithm>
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
        case Refusal::not_flippable: return "not flippable";
        case Refusal::chart_mismatch: return "charts differ";
        case Refusal::chart_inverted: return "a tet would invert in its chart";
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

template <int N>
bool bary_inside(const Eigen::Matrix<double, N, 1>& bary) {
    return bary.allFinite() && (bary.array() > 0.0).all() && std::abs(bary.sum() - 1.0) <= 1e-12;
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

/// Points the neighbour across a moved outer face at its new half-face (nothing on the boundary).
void relink(TetMesh& m, HalfFace outer, HalfFace now) {
    if (outer.valid()) m.tet_adj[outer.v] = now;
}

/// Copies the 4 corners, 4 charts and 6 edges of row `src` to row `dst` (adjacency is written by the
/// caller, which knows every entry).
void copy_corners_edges(TetMesh& m, Tet dst, Tet src) {
    std::copy_n(&m.tet_vert[4 * src.v], 4, &m.tet_vert[4 * dst.v]);
    std::copy_n(&m.tet_uvw[4 * src.v], 4, &m.tet_uvw[4 * dst.v]);
    std::copy_n(&m.tet_edge[6 * src.v], 6, &m.tet_edge[6 * dst.v]);
}

}  // namespace

// ---------------------------------------------------------------------------------------------------
// split_tet
//
//   before: t = (q0 q1 q2 q3)          after: child i = t with q_i replaced by v, i = 0..3
//   child i's face i is t's face i (outer); child i's face j (j != i) is shared with child j's face i.

namespace {

/// Asks for the rows a commit on t will read (adjacency, edges, charts) and for the recycled row it
/// writes first, so their misses overlap the corner-position misses of the decide phase instead of
/// following them: on a store in DRAM the operation is a few rounds of dependent misses, and this
/// removes one. Always inlined: out of line, GCC finds the function pure (prefetches count as no side
/// effect) and deletes the calls, as its result is unused.
[[gnu::always_inline]] inline void prefetch_rows(const TetMesh& m, Tet t) {
    __builtin_prefetch(&m.tet_adj[4 * t.v]);
    __builtin_prefetch(&m.tet_edge[6 * t.v]);
    __builtin_prefetch(&m.tet_uvw[4 * t.v]);
    __builtin_prefetch(&m.tet_uvw[4 * t.v + 3]);  // a 96-byte row spans two lines
    if (m.tet_free.valid()) __builtin_prefetch(&m.tet_adj[4 * m.tet_free.v]);  // the free-list link
}

/// Decide phase of split_tet; on success p is the new vertex's position.
Refusal decide_split_tet(const TetMesh& m, Tet t, const Eigen::Vector4d& bary, Vec3& p) {
    if (!m.alive(t)) return Refusal::dead_element;
    if (!bary_inside<4>(bary)) return Refusal::bad_parameter;
    prefetch_rows(m, t);
    const Vert* q = &m.tet_vert[4 * t.v];
    const Vec3 &p0 = m.pos(q[0]), &p1 = m.pos(q[1]), &p2 = m.pos(q[2]), &p3 = m.pos(q[3]);
    p = bary[0] * p0 + bary[1] * p1 + bary[2] * p2 + bary[3] * p3;
    if (orient3d(p, p1, p2, p3) <= 0 || orient3d(p0, p, p2, p3) <= 0 || orient3d(p0, p1, p, p3) <= 0 ||
        orient3d(p0, p1, p2, p) <= 0)
        return Refusal::degenerate_result;
    return Refusal::none;
}

/// What the children of split_tet are made of: the parent's row (read before any write) and the new ids.
struct SplitTetRows {
    std::array<Vert, 4> q;
    std::array<HalfFace, 4> adj;
    std::array<Vec3, 4> uvw;
    std::array<Edge, 6> ed;
    std::array<Tet, 4> c;
    std::array<Edge, 4> ev;  ///< (q_i, v)
    Vert v;
    Vec3 w;                  ///< v's chart coordinates
};

/// Writes child I (t with corner I replaced by v). I is a template parameter so the row is straight-line
/// stores. Child 0 is t's own row: only the entries that change are written, and its outer face 0 keeps
/// its id, so the neighbour there is not touched.
template <int I>
void write_split_tet_child(TetMesh& m, const SplitTetRows& r) {
    const Tet ci = r.c[I];
    Vert* vq = &m.tet_vert[4 * ci.v];
    Vec3* vu = &m.tet_uvw[4 * ci.v];
    Edge* ve = &m.tet_edge[6 * ci.v];
    HalfFace* va = &m.tet_adj[4 * ci.v];
    for (int j = 0; j < 4; ++j) {
        if (j == I) {
            vq[j] = r.v;
            vu[j] = r.w;
        } else if (I != 0) {
            vq[j] = r.q[j];
            vu[j] = r.uvw[j];
        }
    }
    for (int k = 0; k < 6; ++k) {
        const int x = local::edge_vert[k][0], y = local::edge_vert[k][1];
        if (x == I) ve[k] = r.ev[y];
        else if (y == I) ve[k] = r.ev[x];
        else if (I != 0) ve[k] = r.ed[k];
    }
    for (int j = 0; j < 4; ++j) {
        if (j != I) va[j] = hf(r.c[j], I);
        else if (I != 0) {
            va[j] = r.adj[j];
            relink(m, r.adj[j], hf(ci, j));
        }
    }
}

void record_split_tet(MeshDelta& d, const SplitTetRows& r) {
    const Tet t = r.c[0];
    d.new_vert = r.v;
    for (int i = 0; i < 4; ++i) d.edge_fresh.push_back(r.ev[i]);
    for (int i = 0; i < 4; ++i) {
        const Tet ci = r.c[i];
        for (int j = 0; j < 4; ++j) {
            if (j == i) d.hf_from.emplace_back(hf(ci, i), hf(t, i));
            else d.hf_fresh.push_back(hf(ci, j));
        }
        d.tet_from.emplace_back(ci, t);
    }
}

}  // namespace

Refusal can_split_tet(const TetMesh& m, Tet t, const Eigen::Vector4d& bary) {
    Vec3 p;
    return decide_split_tet(m, t, bary, p);
}

SplitTetResult split_tet(TetMesh& m, Tet t, const Eigen::Vector4d& bary) {
    SplitTetResult res;
    Vec3 p;
    if ((res.why = decide_split_tet(m, t, bary, p)) != Refusal::none) return res;
    // gather
    SplitTetRows r;
    std::copy_n(&m.tet_vert[4 * t.v], 4, r.q.begin());
    std::copy_n(&m.tet_adj[4 * t.v], 4, r.adj.begin());
    std::copy_n(&m.tet_uvw[4 * t.v], 4, r.uvw.begin());
    std::copy_n(&m.tet_edge[6 * t.v], 6, r.ed.begin());
    for (int i = 1; i < 4; ++i)  // the relinked neighbours and the re-anchored elements, written below
        if (r.adj[i].valid()) __builtin_prefetch(&m.tet_adj[r.adj[i].v], 1);
    __builtin_prefetch(&m.vert_hf[r.q[0].v], 1);
    for (int k = 0; k < 3; ++k) __builtin_prefetch(&m.edge_hf[r.ed[k].v], 1);
    r.w = bary[0] * r.uvw[0] + bary[1] * r.uvw[1] + bary[2] * r.uvw[2] + bary[3] * r.uvw[3];
    // commit (allocation order fixes the ids: v, children 1..3, edges (q_i, v))
    r.v = m.alloc_vert(p);
    r.c = {t, m.alloc_tet(), m.alloc_tet(), m.alloc_tet()};
    for (int i = 0; i < 4; ++i) r.ev[i] = m.alloc_edge(r.q[i], r.v);
    write_split_tet_child<1>(m, r);
    write_split_tet_child<2>(m, r);
    write_split_tet_child<3>(m, r);
    write_split_tet_child<0>(m, r);
    // Anchors. Child 0 is t with q0 replaced: every anchor into t of an element without q0 still holds,
    // anchors elsewhere are untouched, so only q0, its three edges and the new elements are written.
    const auto& c = r.c;
    m.vert_hf[r.v.v] = hf(c[0], 1);
    m.vert_hf[r.q[0].v] = hf(c[1], 1);                 // (q0 q3 q2)
    m.edge_hf[r.ed[1].v] = m.edge_hf[r.ed[2].v] = hf(c[1], 1);
    m.edge_hf[r.ed[0].v] = hf(c[2], 2);                // (q0 q1 q3)
    for (int i = 0; i < 4; ++i) {
        const int j = (i + 1) & 3;  // child j keeps q_i and holds v
        m.edge_hf[r.ev[i].v] = hf(c[j], local::edge_face[edge_of[i][j]][0]);
    }
    if (MeshDelta* d = recording(m, MeshOp::split_tet)) record_split_tet(*d, r);
    res.v = r.v;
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

namespace {

/// Decide phase of split_face; on success fills fv, side (returns its count in n) and p.
Refusal decide_split_face(const TetMesh& m, HalfFace h, const Eigen::Vector3d& bary, std::array<Vert, 3>& fv,
                          std::array<FaceSide, 2>& side, int& n, Vec3& p) {
    if (!h.valid() || !m.alive(tet_of(h))) return Refusal::dead_element;
    if (!bary_inside<3>(bary)) return Refusal::bad_parameter;
    prefetch_rows(m, tet_of(h));
    if (const HalfFace o = m.opp(h); o.valid()) prefetch_rows(m, tet_of(o));
    fv = m.hf_verts(h);
    p = bary[0] * m.pos(fv[0]) + bary[1] * m.pos(fv[1]) + bary[2] * m.pos(fv[2]);
    n = face_sides(m, h, side);
    for (int s = 0; s < n; ++s)
        for (int j = 0; j < 3; ++j)
            if (!child_positive(m, side[s].t, side[s].slot[j], p)) return Refusal::degenerate_result;
    return Refusal::none;
}

void record_split_face(MeshDelta& d, Vert v, const std::array<Edge, 3>& ef, const std::array<Edge, 2>& ea,
                       const std::array<FaceSide, 2>& side, const std::array<std::array<Tet, 3>, 2>& c, int n) {
    d.new_vert = v;
    for (int j = 0; j < 3; ++j) d.edge_fresh.push_back(ef[j]);
    for (int s = 0; s < n; ++s) d.edge_fresh.push_back(ea[s]);
    for (int s = 0; s < n; ++s) {
        const FaceSide& fs = side[s];
        for (int j = 0; j < 3; ++j) {
            const Tet cj = c[s][j];
            d.hf_from.emplace_back(hf(cj, fs.slot[j]), hf(fs.t, fs.slot[j]));
            d.hf_from.emplace_back(hf(cj, fs.apex), hf(fs.t, fs.apex));
            for (int jj = 0; jj < 3; ++jj)
                if (jj != j) d.hf_fresh.push_back(hf(cj, fs.slot[jj]));
            d.tet_from.emplace_back(cj, fs.t);
        }
    }
}

}  // namespace

Refusal can_split_face(const TetMesh& m, HalfFace h, const Eigen::Vector3d& bary) {
    std::array<Vert, 3> fv;
    std::array<FaceSide, 2> side;
    int n = 0;
    Vec3 p;
    return decide_split_face(m, h, bary, fv, side, n, p);
}

SplitFaceResult split_face(TetMesh& m, HalfFace h, const Eigen::Vector3d& bary) {
    SplitFaceResult res;
    std::array<Vert, 3> fv;
    std::array<FaceSide, 2> side;
    int n = 0;
    Vec3 p;
    if ((res.why = decide_split_face(m, h, bary, fv, side, n, p)) != Refusal::none) return res;
    // gather
    std::array<std::array<HalfFace, 4>, 2> adj;
    std::array<std::array<Edge, 6>, 2> ed;
    std::array<Vec3, 2> w;
    for (int s = 0; s < n; ++s) {
        const Tet t = side[s].t;
        const Vec3* u = &m.tet_uvw[4 * t.v];
        w[s] = bary[0] * u[side[s].slot[0]] + bary[1] * u[side[s].slot[1]] + bary[2] * u[side[s].slot[2]];
        std::copy_n(&m.tet_adj[4 * t.v], 4, adj[s].begin());
        std::copy_n(&m.tet_edge[6 * t.v], 6, ed[s].begin());
    }
    // commit (allocation order fixes the ids)
    const Vert v = m.alloc_vert(p);
    std::array<Edge, 3> ef;  // (f_j, v)
    for (int j = 0; j < 3; ++j) ef[j] = m.alloc_edge(fv[j], v);
    std::array<Edge, 2> ea;  // (apex_s, v)
    std::array<std::array<Tet, 3>, 2> c;
    for (int s = 0; s < n; ++s) {
        const Tet t = side[s].t;
        ea[s] = m.alloc_edge(m.vert(t, side[s].apex), v);
        c[s] = {t, m.alloc_tet(), m.alloc_tet()};
    }
    for (int s = 0; s < n; ++s) {
        const FaceSide& fs = side[s];
        // children 1 and 2 first, from the parent's row; child 0 is the parent's row, rewritten last
        for (int j : {1, 2, 0}) {
            const Tet cj = c[s][j];
            const int r = fs.slot[j];  // replaced slot
            if (j != 0) copy_corners_edges(m, cj, fs.t);
            m.tet_vert[4 * cj.v + r] = v;
            m.tet_uvw[4 * cj.v + r] = w[s];
            Edge* ce = &m.tet_edge[6 * cj.v];
            ce[edge_of[r][fs.apex]] = ea[s];
            ce[edge_of[r][fs.slot[(j + 1) % 3]]] = ef[(j + 1) % 3];
            ce[edge_of[r][fs.slot[(j + 2) % 3]]] = ef[(j + 2) % 3];
            HalfFace* ca = &m.tet_adj[4 * cj.v];
            // interior faces towards the siblings
            for (int jj = 0; jj < 3; ++jj)
                if (jj != j) ca[fs.slot[jj]] = hf(c[s][jj], r);
            if (j == 0) continue;  // child 0 keeps t's outer face and its sub-face's opposite (same ids)
            // outer face: the parent's face opposite f_j
            ca[r] = adj[s][r];
            relink(m, adj[s][r], hf(cj, r));
            // sub-face j of the split face, glued to the other side's child j
            ca[fs.apex] = n == 2 ? hf(c[1 - s][j], side[1 - s].apex) : HalfFace{};
        }
    }
    // Anchors. Child (s, 0) is t_s with f0 replaced: every anchor into t_s of an element without f0 still
    // holds, so only f0, its edges and the new elements are written.
    const FaceSide& f0 = side[0];
    m.vert_hf[v.v] = hf(c[0][0], f0.apex);
    m.vert_hf[fv[0].v] = hf(c[0][1], f0.slot[1]);                                  // (apex f0 f2)
    m.edge_hf[ed[0][edge_of[f0.slot[0]][f0.slot[2]]].v] = hf(c[0][1], f0.slot[1]);  // (f0 f2)
    m.edge_hf[ed[0][edge_of[f0.slot[0]][f0.slot[1]]].v] = hf(c[0][2], f0.slot[2]);  // (f0 f1)
    for (int j = 0; j < 3; ++j) m.edge_hf[ef[j].v] = hf(c[0][(j + 1) % 3], f0.apex);
    for (int s = 0; s < n; ++s) {
        const FaceSide& fs = side[s];
        m.edge_hf[ea[s].v] = hf(c[s][0], fs.slot[1]);                                // (apex v f2)
        m.edge_hf[ed[s][edge_of[fs.apex][fs.slot[0]]].v] = hf(c[s][1], fs.slot[1]);  // (apex f0)
    }
    if (MeshDelta* d = recording(m, MeshOp::split_face)) record_split_face(*d, v, ef, ea, side, c, n);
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
    // the rows the commit reads besides those the walk read (see prefetch_rows)
    for (const RingTet& r : ring) {
        __builtin_prefetch(&m.tet_edge[6 * r.t.v]);
        __builtin_prefetch(&m.tet_uvw[4 * r.t.v]);
        __builtin_prefetch(&m.tet_uvw[4 * r.t.v + 3]);
    }
    for (const RingTet& r : ring)
        if (!child_positive(m, r.t, r.lb, p) || !child_positive(m, r.t, r.la, p)) return Refusal::degenerate_result;
    return Refusal::none;
}

namespace {

void record_split_edge(MeshDelta& d, Edge e, Edge upper, Vert v, const std::vector<RingTet>& ring,
                       const std::vector<Tet>& nb, const std::vector<Edge>& link_edge) {
    d.new_vert = v;
    d.edge_from.emplace_back(e, e);
    d.edge_from.emplace_back(upper, e);
    for (const Edge le : link_edge) d.edge_fresh.push_back(le);
    for (std::size_t i = 0; i < ring.size(); ++i) {
        const RingTet& r = ring[i];
        const Tet t = r.t, n = nb[i];
        d.hf_from.emplace_back(hf(n, r.la), hf(t, r.la));
        d.hf_from.emplace_back(hf(n, r.lc), hf(t, r.lc));
        d.hf_from.emplace_back(hf(n, r.ld), hf(t, r.ld));
        d.hf_from.emplace_back(hf(t, r.lc), hf(t, r.lc));
        d.hf_from.emplace_back(hf(t, r.ld), hf(t, r.ld));
        d.hf_fresh.push_back(hf(n, r.lb));
        d.hf_fresh.push_back(hf(t, r.la));
        d.tet_from.emplace_back(t, t);
        d.tet_from.emplace_back(n, t);
    }
}

}  // namespace

SplitEdgeResult split_edge(TetMesh& m, Edge e, double s) {
    SplitEdgeResult res;
    if ((res.why = can_split_edge(m, e, s)) != Refusal::none) return res;
    auto& sc = m.scratch();
    const auto& ring = sc.ring;  // filled by can_split_edge
    const auto k = static_cast<std::uint32_t>(ring.size());
    const bool open = !m.tet_adj[4 * ring.front().t.v + ring.front().ld].valid();
    const Vert a = m.edge_v(e, 0), b = m.edge_v(e, 1);
    const Vec3 p = (1.0 - s) * m.pos(a) + s * m.pos(b);
    // commit (allocation order fixes the ids: v, upper, link edges, children)
    const Vert v = m.alloc_vert(p);
    const Edge upper = m.alloc_edge(v, b);
    m.edge_vert[2 * e.v + 1] = v;
    // link edges (v, c_i), plus (v, d_{k-1}) on an open ring
    auto& link_edge = sc.link_edges;
    link_edge.resize(k + (open ? 1 : 0));
    for (std::uint32_t i = 0; i < k; ++i) link_edge[i] = m.alloc_edge(v, m.vert(ring[i].t, ring[i].lc));
    if (open) link_edge[k] = m.alloc_edge(v, m.vert(ring[k - 1].t, ring[k - 1].ld));
    auto le_d = [&](std::uint32_t i) { return link_edge[open ? i + 1 : (i + 1 == k ? 0 : i + 1)]; };
    auto& nb = sc.tets;
    nb.resize(k);
    for (std::uint32_t i = 0; i < k; ++i) nb[i] = m.alloc_tet();
    for (std::uint32_t i = 0; i < k; ++i) {
        const RingTet& r = ring[i];
        const Tet t = r.t, n = nb[i];
        copy_corners_edges(m, n, t);
        HalfFace* ta = &m.tet_adj[4 * t.v];
        HalfFace* na = &m.tet_adj[4 * n.v];
        Vec3* tu = &m.tet_uvw[4 * t.v];
        const Vec3 w = (1.0 - s) * tu[r.la] + s * tu[r.lb];
        // n_i = (v b c d): the outer face opposite a moves here, the ring faces glue to n_{i±1}
        m.tet_vert[4 * n.v + r.la] = v;
        m.tet_uvw[4 * n.v + r.la] = w;
        Edge* ne = &m.tet_edge[6 * n.v];
        ne[edge_of[r.la][r.lb]] = upper;
        ne[edge_of[r.la][r.lc]] = link_edge[i];
        ne[edge_of[r.la][r.ld]] = le_d(i);
        na[r.la] = ta[r.la];
        relink(m, ta[r.la], hf(n, r.la));
        na[r.lb] = hf(t, r.la);
        const HalfFace oc = ta[r.lc], od = ta[r.ld];
        na[r.lc] = oc.valid() ? hf(nb[i + 1 == k ? 0 : i + 1], lf_of(oc)) : HalfFace{};
        na[r.ld] = od.valid() ? hf(nb[i == 0 ? k - 1 : i - 1], lf_of(od)) : HalfFace{};
        // t_i = (a v c d): keeps its ring faces (the neighbours keep their ids too)
        m.tet_vert[4 * t.v + r.lb] = v;
        tu[r.lb] = w;
        Edge* te = &m.tet_edge[6 * t.v];
        te[edge_of[r.lb][r.lc]] = link_edge[i];
        te[edge_of[r.lb][r.ld]] = le_d(i);
        ta[r.la] = hf(n, r.lb);
        // Anchors of the edges that left t_i: (b, c_i) now lives in n_i only (each once: it is (b, d) of
        // t_{i-1}); e = (a, v) and the edges at a keep valid anchors in t_i.
        m.edge_hf[ne[edge_of[r.lb][r.lc]].v] = hf(n, r.la);
        m.edge_hf[link_edge[i].v] = hf(t, r.la);
    }
    const RingTet& r0 = ring[0];
    if (open) {
        const RingTet& rl = ring[k - 1];
        m.edge_hf[m.tet_edge[6 * nb[k - 1].v + edge_of[rl.lb][rl.ld]].v] = hf(nb[k - 1], rl.la);
        m.edge_hf[link_edge[k].v] = hf(rl.t, rl.la);
    }
    m.vert_hf[v.v] = hf(r0.t, r0.la);
    m.vert_hf[b.v] = hf(nb[0], r0.la);
    m.edge_hf[upper.v] = hf(nb[0], r0.lc);
    if (MeshDelta* d = recording(m, MeshOp::split_edge)) record_split_edge(*d, e, upper, v, ring, nb, link_edge);
    res.v = v;
    res.upper = upper;
    res.new_tets = std::span<const Tet>(nb.data(), nb.size());
    notify(m);
    return res;
}

}  // namespace hexc
