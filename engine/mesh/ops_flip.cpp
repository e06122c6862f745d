/// Flips: face swap (2-3) and edge removal (3-2). Both replace a small cavity of tets by another
/// tetrahedrization of the same polyhedron, so they share one commit (retet): the cavity's outer faces,
/// its edges and its vertices are kept, only the rows of the cavity tets and their inner faces change.
#include <algorithm>

#include "mesh/ops.hpp"

namespace hexc {

namespace {

using Triple = std::array<std::uint32_t, 3>;

Triple sorted_triple(Vert a, Vert b, Vert c) {
    Triple t{a.v, b.v, c.v};
    std::sort(t.begin(), t.end());
    return t;
}

/// One new tet of a cavity: corners and their chart coordinates, positively oriented.
struct NewTet {
    std::array<Vert, 4> q;
    std::array<Vec3, 4> uvw;
};

/// The chart coordinates of vertex v in tet t. Pre: v is a corner of t.
const Vec3& uvw_at(const TetMesh& m, Tet t, Vert v) { return m.tet_uvw[4 * t.v + m.local_vert(t, v)]; }

/// Whether the cavity tets give every shared corner the same chart coordinates (one chart) up to
/// rounding: 1e-9 relative to the coordinates' size. Operations on the mesh leave differences of ~1e-13
/// between neighbours of one chart (rigid transports, interpolation), while a transition between charts
/// (a rotation and an integer translation) moves coordinates by their own order.
bool one_chart(const TetMesh& m, std::span<const Tet> tets) {
    for (std::size_t i = 0; i < tets.size(); ++i)
        for (std::size_t j = i + 1; j < tets.size(); ++j)
            for (int k = 0; k < 4; ++k) {
                const Vert v = m.vert(tets[i], k);
                const int l = m.local_vert(tets[j], v);
                if (l >= 0 && !same_chart_point(m.tet_uvw[4 * tets[i].v + k], m.tet_uvw[4 * tets[j].v + l])) return false;
            }
    return true;
}

bool positive(const TetMesh& m, const NewTet& n) {
    return orient3d(m.pos(n.q[0]), m.pos(n.q[1]), m.pos(n.q[2]), m.pos(n.q[3])) > 0 &&
           orient3d(n.uvw[0], n.uvw[1], n.uvw[2], n.uvw[3]) > 0;
}

/// Rewrites the cavity `old` (live, face-connected tets) as the tets `fresh`, which tetrahedralize the same
/// polyhedron with the same outer faces. Reuses old ids in order, allocates or frees the difference, keeps
/// every edge still used, allocates the new ones, frees the unused ones, re-anchors the cavity's vertices
/// and edges and records the delta. Pre: every check passed (this only writes). Returns the new tets.
template <std::size_t NO, std::size_t NN>
std::array<Tet, 3> retet(TetMesh& m, MeshOp op, const std::array<Tet, NO>& old, const std::array<NewTet, NN>& fresh,
                         Edge& new_edge) {
    MeshDelta* d = nullptr;
    if (m.listener) {
        d = &m.delta_for_commit();
        d->clear(op);
    }
    // gather (reads only): outer faces by vertex triple, and the cavity's edges by vertex pair
    struct Outer {
        Triple key;
        HalfFace src, nb;
    };
    std::array<Outer, 4 * NO> outer{};
    std::size_t n_outer = 0;
    auto in_old = [&](Tet t) { return std::find(old.begin(), old.end(), t) != old.end(); };
    for (const Tet t : old)
        for (int lf = 0; lf < 4; ++lf) {
            const HalfFace h = hf(t, lf);
            const HalfFace o = m.opp(h);
            if (o.valid() && in_old(tet_of(o))) continue;
            const auto v = m.hf_verts(h);
            outer[n_outer++] = {sorted_triple(v[0], v[1], v[2]), h, o};
        }
    struct OldEdge {
        Vert a, b;
        Edge e;
        bool used;
    };
    std::array<OldEdge, 6 * NO> edges{};
    std::size_t n_edges = 0;
    for (const Tet t : old)
        for (int k = 0; k < 6; ++k) {
            const Edge e = m.edge(t, k);
            bool known = false;
            for (std::size_t i = 0; i < n_edges; ++i) known = known || edges[i].e == e;
            if (!known) edges[n_edges++] = {m.edge_v(e, 0), m.edge_v(e, 1), e, false};
        }
    // commit: ids
    std::array<Tet, 3> ids{};
    for (std::size_t i = 0; i < NN; ++i) ids[i] = i < NO ? old[i] : m.alloc_tet();
    if (d)
        for (std::size_t i = 0; i < NN; ++i) d->tet_from.emplace_back(ids[i], old[0]);
    // rows: corners, charts, edges
    for (std::size_t i = 0; i < NN; ++i) {
        const Tet t = ids[i];
        for (int j = 0; j < 4; ++j) {
            m.tet_vert[4 * t.v + j] = fresh[i].q[j];
            m.tet_uvw[4 * t.v + j] = fresh[i].uvw[j];
        }
        for (int k = 0; k < 6; ++k) {
            const Vert a = fresh[i].q[local::edge_vert[k][0]], b = fresh[i].q[local::edge_vert[k][1]];
            Edge e;
            for (std::size_t x = 0; x < n_edges && !e.valid(); ++x)
                if ((edges[x].a == a && edges[x].b == b) || (edges[x].a == b && edges[x].b == a)) {
                    e = edges[x].e;
                    edges[x].used = true;
                }
            if (!e.valid()) {
                e = m.alloc_edge(a, b);
                new_edge = e;
                edges[n_edges++] = {a, b, e, true};
                if (d) d->edge_fresh.push_back(e);
            }
            m.tet_edge[6 * t.v + k] = e;
        }
    }
    // adjacency: inner faces pair up among the new tets, outer faces take the old face's neighbour
    for (std::size_t i = 0; i < NN; ++i)
        for (int lf = 0; lf < 4; ++lf) {
            const HalfFace h = hf(ids[i], lf);
            const auto v = m.hf_verts(h);
            const Triple key = sorted_triple(v[0], v[1], v[2]);
            bool inner = false;
            for (std::size_t j = 0; j < NN && !inner; ++j) {
                if (j == i) continue;
                for (int lg = 0; lg < 4; ++lg) {
                    const auto w = m.hf_verts(hf(ids[j], lg));
                    if (sorted_triple(w[0], w[1], w[2]) != key) continue;
                    m.tet_adj[h.v] = hf(ids[j], lg);
                    inner = true;
                    if (d) d->hf_fresh.push_back(h);
                    break;
                }
            }
            if (inner) continue;
            for (std::size_t x = 0; x < n_outer; ++x) {
                if (outer[x].key != key) continue;
                m.tet_adj[h.v] = outer[x].nb;
                if (outer[x].nb.valid()) m.tet_adj[outer[x].nb.v] = h;
                if (d) d->hf_from.emplace_back(h, outer[x].src);
                break;
            }
        }
    // anchors: every vertex and edge of the cavity gets a half-face of a new tet
    for (std::size_t i = 0; i < NN; ++i) {
        const Tet t = ids[i];
        for (int j = 0; j < 4; ++j) m.vert_hf[fresh[i].q[j].v] = hf(t, (j + 1) & 3);
        for (int k = 0; k < 6; ++k) m.edge_hf[m.tet_edge[6 * t.v + k].v] = hf(t, local::edge_face[k][0]);
    }
    // free what the new tetrahedrization does not use
    for (std::size_t x = 0; x < n_edges; ++x)
        if (!edges[x].used) {
            if (d) d->edges_freed.push_back(edges[x].e);
            m.free_edge(edges[x].e);
        }
    for (std::size_t i = NN; i < NO; ++i) {
        if (d) d->tets_freed.push_back(old[i]);
        m.free_tet(old[i]);
    }
    if (d) m.listener->on_change(m, *d);
    return ids;
}

// ---------------------------------------------------------------------------------------------------
// 2-3

struct Gather23 {
    std::array<Tet, 2> old;
    std::array<NewTet, 3> fresh;
};

Refusal decide_23(const TetMesh& m, HalfFace h, Gather23& g) {
    if (!h.valid() || !m.alive(tet_of(h))) return Refusal::dead_element;
    const HalfFace o = m.opp(h);
    if (!o.valid()) return Refusal::not_flippable;
    const Tet t0 = tet_of(h), t1 = tet_of(o);
    const auto f = m.hf_verts(h);  // outward of t0: (a, b, c) with d behind, so (a, c, b, d) is positive
    const Vert d = m.vert(t0, lf_of(h)), e = m.vert(t1, lf_of(o));
    if (m.find_edge(d, e).valid()) return Refusal::not_flippable;
    g.old = {t0, t1};
    if (!one_chart(m, g.old)) return Refusal::chart_mismatch;
    // e lies on the outward side of (a, b, c), so (x, y, z, e) is positive for the face's cyclic order;
    // when the segment d-e crosses the face, d is on z's side of the plane (x, y, e), so (x, y, d, e) is
    // positive for each face edge (x, y). The exact tests below refuse every other configuration.
    for (int k = 0; k < 3; ++k) {
        const Vert x = f[k], y = f[(k + 1) % 3];
        NewTet& n = g.fresh[k];
        n.q = {x, y, d, e};
        n.uvw = {uvw_at(m, t0, x), uvw_at(m, t0, y), uvw_at(m, t0, d), uvw_at(m, t1, e)};
        if (!positive(m, n)) return Refusal::degenerate_result;
    }
    if (m.listener && !m.listener->allow_flip(m, g.old, Edge{})) return Refusal::vetoed;
    return Refusal::none;
}

// ---------------------------------------------------------------------------------------------------
// 3-2

struct Gather32 {
    std::array<Tet, 3> old;
    std::array<NewTet, 2> fresh;
};

/// Whether a face (x, y, z) exists outside the tets `except`. O(star of x).
bool face_exists(const TetMesh& m, Vert x, Vert y, Vert z, std::span<const Tet> except) {
    std::vector<Tet>& star = m.scratch().nav;
    m.vert_star(x, star);
    for (const Tet t : star) {
        if (std::find(except.begin(), except.end(), t) != except.end()) continue;
        if (m.local_vert(t, y) >= 0 && m.local_vert(t, z) >= 0) return true;
    }
    return false;
}

Refusal decide_32(const TetMesh& m, Edge e, Gather32& g) {
    if (!m.alive(e)) return Refusal::dead_element;
    std::vector<RingTet>& ring = m.scratch().ring;
    m.edge_ring(e, ring);
    if (ring.size() != 3 || m.is_boundary(e)) return Refusal::not_flippable;
    for (int i = 0; i < 3; ++i) g.old[i] = ring[i].t;
    const Vert a = m.edge_v(e, 0), b = m.edge_v(e, 1);
    // ring tet i is (a, b, c_i, c_{i+1}) positive, so the ring c0 -> c1 -> c2 turns right-handed about a->b
    const Vert c0 = m.vert(ring[0].t, ring[0].lc), c1 = m.vert(ring[1].t, ring[1].lc), c2 = m.vert(ring[2].t, ring[2].lc);
    if (!one_chart(m, g.old)) return Refusal::chart_mismatch;
    if (face_exists(m, c0, c1, c2, g.old)) return Refusal::not_flippable;
    const Tet t0 = ring[0].t, t1 = ring[1].t, t2 = ring[2].t;
    // (a, b, c0, c1) positive puts (c0 - a) x (c1 - a) along a->b: the ring turns counter-clockwise seen
    // from b, so (c0, c1, c2, b) and (c0, c2, c1, a) are positive when the triangle separates a from b.
    // The exact tests below refuse every other configuration.
    g.fresh[0].q = {c0, c1, c2, b};
    g.fresh[0].uvw = {uvw_at(m, t0, c0), uvw_at(m, t1, c1), uvw_at(m, t2, c2), uvw_at(m, t0, b)};
    g.fresh[1].q = {c0, c2, c1, a};
    g.fresh[1].uvw = {uvw_at(m, t0, c0), uvw_at(m, t2, c2), uvw_at(m, t1, c1), uvw_at(m, t0, a)};
    for (const NewTet& n : g.fresh)
        if (!positive(m, n)) return Refusal::degenerate_result;
    if (m.listener && !m.listener->allow_flip(m, g.old, e)) return Refusal::vetoed;
    return Refusal::none;
}

}  // namespace

Refusal can_flip_23(const TetMesh& m, HalfFace h) {
    Gather23 g;
    return decide_23(m, h, g);
}

FlipResult flip_23(TetMesh& m, HalfFace h) {
    FlipResult r;
    Gather23 g;
    r.why = decide_23(m, h, g);
    if (!r.ok()) return r;
    r.tets = retet(m, MeshOp::flip_23, g.old, g.fresh, r.edge);
    r.n_tets = 3;
    return r;
}

Refusal can_flip_32(const TetMesh& m, Edge e) {
    Gather32 g;
    return decide_32(m, e, g);
}

FlipResult flip_32(TetMesh& m, Edge e) {
    FlipResult r;
    Gather32 g;
    r.why = decide_32(m, e, g);
    if (!r.ok()) return r;
    Edge unused;
    r.tets = retet(m, MeshOp::flip_32, g.old, g.fresh, unused);
    r.n_tets = 2;
    return r;
}

}  // namespace hexc
