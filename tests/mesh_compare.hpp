#pragma once
/// Mesh comparisons shared by the local-operation suites: element counts (with a doctest printer) and
/// "a refused operation leaves the mesh bit-identical".
#include <doctest/doctest.h>

#include <cstdint>

#include "core/str.hpp"
#include "mesh/tet_mesh.hpp"

namespace hexc::testing {

struct Counts {
    std::uint32_t v, e, f, t;
    bool operator==(const Counts&) const = default;
};
inline Counts counts(const TetMesh& m) { return {m.n_verts(), m.n_edges(), m.n_faces(), m.n_tets()}; }
inline doctest::String toString(const Counts& c) {
    // NB: str() rather than "V" + std::to_string(...): GCC 12 -O3 warns falsely (-Wrestrict) on that.
    return doctest::String(str("V", c.v, " E", c.e, " F", c.f, " T", c.t).c_str());
}

/// Every array of the store, for "a refused operation leaves the mesh bit-identical".
inline bool identical(const TetMesh& a, const TetMesh& b) {
    return a.tet_vert == b.tet_vert && a.tet_adj == b.tet_adj && a.tet_edge == b.tet_edge && a.tet_uvw == b.tet_uvw &&
           a.tet_gen == b.tet_gen && a.edge_vert == b.edge_vert && a.edge_hf == b.edge_hf && a.edge_gen == b.edge_gen &&
           a.vert_pos == b.vert_pos && a.vert_hf == b.vert_hf && a.vert_gen == b.vert_gen && a.tet_free == b.tet_free &&
           a.edge_free == b.edge_free && a.vert_free == b.vert_free && a.n_tets() == b.n_tets() &&
           a.n_edges() == b.n_edges() && a.n_verts() == b.n_verts();
}

}  // namespace hexc::testing
