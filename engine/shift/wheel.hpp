#pragma once
/// Wheel: the faces and tets around one edge e = (a, b), indexed the way ARCPATCHSHIFT sweeps them.
///
///   tet i   = ring tet i of TetMesh::edge_ring (a, b, c_i, d_i positive)
///   face i  = (a, b, c_i): between tet i-1 and tet i; outer vertex c_i
///   closed ring (interior edge): n tets, n faces, indices mod n
///   open ring (boundary edge):   n tets, n+1 faces; faces 0 and n lie on the boundary
///
/// Refinement changes tet ids and the ring's start, so callers name a face by its outer vertex
/// (find), which a split of any other face or tet of the wheel leaves intact.
#include <vector>

#include "mesh/tet_mesh.hpp"

namespace hexc::shift_detail {

struct Wheel {
    Edge e;
    std::vector<RingTet> ring;
    bool closed = false;

    void load(const TetMesh& m, Edge edge) {
        e = edge;
        m.edge_ring(edge, ring);
        const RingTet& r = ring.front();
        closed = m.opp(hf(r.t, r.ld)).valid();
    }
    [[nodiscard]] int n_tets() const { return static_cast<int>(ring.size()); }
    [[nodiscard]] int n_faces() const { return closed ? n_tets() : n_tets() + 1; }
    /// Index i wrapped into the ring (closed rings only wrap).
    [[nodiscard]] int wrap(int i) const {
        const int n = n_tets();
        return closed ? ((i % n) + n) % n : i;
    }
    [[nodiscard]] Vert outer(const TetMesh& m, int i) const {
        if (i < n_tets()) return m.vert(ring[i].t, ring[i].lc);
        const RingTet& r = ring.back();
        return m.vert(r.t, r.ld);
    }
    /// Face i seen from tet i (invalid for the last face of an open ring).
    [[nodiscard]] HalfFace plus(int i) const {
        i = wrap(i);
        return i < n_tets() ? hf(ring[i].t, ring[i].ld) : HalfFace{};
    }
    /// Face i seen from tet i-1 (invalid for face 0 of an open ring).
    [[nodiscard]] HalfFace minus(int i) const {
        if (closed) {
            const RingTet& r = ring[wrap(i - 1)];
            return hf(r.t, r.lc);
        }
        return i == 0 ? HalfFace{} : hf(ring[i - 1].t, ring[i - 1].lc);
    }
    /// Either half-face of face i.
    [[nodiscard]] HalfFace any(int i) const { return plus(i).valid() ? plus(i) : minus(i); }
    /// The face whose outer vertex is x, or -1.
    [[nodiscard]] int find(const TetMesh& m, Vert x) const {
        for (int i = 0; i < n_faces(); ++i)
            if (outer(m, i) == x) return i;
        return -1;
    }
};

}  // namespace hexc::shift_detail
