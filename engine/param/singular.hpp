#pragma once
/// Singular edges of a seamless map (REFERENCE-NOTES §2.3).
///
/// Interior edge: the holonomy is the composition of the face transitions once around the edge's ring
/// (translations dropped). It is a rotation about the edge's parametric axis, by a quarter turn per
/// missing (or extra) right angle: walking right-handed about a -> b, a valence-3 edge (parametric angle
/// sum 270°) comes back rotated by +90° about its own direction, a valence-5 edge by -90°. The index is
/// valence - 4, read from the parametric angle sum (each tet's dihedral angle in its own chart, rounded
/// to quarter turns); the holonomy must agree with it modulo 4, or the map is no seamless map.
///
/// Boundary edge: index = (angle between the two boundary faces in parameter space)/90° - 2, so -1 is a
/// convex 90° edge and +1 a concave 270° one.
///
/// A singular edge (index != 0) must be axis-aligned in its charts (constant in two coordinates).
#include <cstdint>
#include <span>
#include <vector>

#include "core/exact.hpp"
#include "mesh/tet_mesh.hpp"
#include "param/charts.hpp"

namespace hexc {

struct SingularEdges {
    /// Per edge slot: the index above (0 regular, also for dead edges).
    std::vector<std::int8_t> edge_index;
    /// Per edge slot: 1 for a live boundary edge (its ring is open).
    std::vector<std::uint8_t> edge_boundary;
    std::uint32_t interior = 0;        ///< interior edges with index != 0
    std::uint32_t valence3 = 0;        ///< of those, index -1
    std::uint32_t valence5 = 0;        ///< of those, index +1
    std::uint32_t boundary_90 = 0;     ///< boundary edges with index -1 (convex)
    std::uint32_t boundary_270 = 0;    ///< boundary edges with index +1 (concave)
    std::uint32_t boundary_other = 0;  ///< boundary edges with another non-zero index

    [[nodiscard]] int index(Edge e) const { return edge_index[e.v]; }
    [[nodiscard]] bool singular(Edge e) const { return edge_index[e.v] != 0; }
    /// Singular and interior: the edges a singular arc runs along (boundary ones are domain creases).
    [[nodiscard]] bool interior_singular(Edge e) const { return edge_index[e.v] != 0 && !edge_boundary[e.v]; }
};

/// The parametric dihedral angle sum around e (radians): each tet's angle at e in its own chart, from
/// tet_uvw's doubles (a measurement: it is rounded to quarter turns). O(ring).
[[nodiscard]] double param_angle_sum(const TetMesh& m, Edge e);

/// The holonomy rotation around interior edge e: the face transitions' rotations composed once around
/// its ring, starting and ending in the chart of the ring's first tet. Pre: e is interior. O(ring).
[[nodiscard]] RotId edge_holonomy(const TetMesh& m, const FaceTransitions& tr, Edge e);

/// Classifies every live edge. Pre: uvw = exact_charts(m, ...), tr = face_transitions(m, uvw).
/// Throws ParamError naming the edge when the holonomy of an interior edge is no rotation about the
/// edge's own axis or disagrees with its angle sum, or a singular edge is not axis-aligned.
/// Cost: O(T) (every ring once).
[[nodiscard]] SingularEdges find_singular_edges(const TetMesh& m, std::span<const Vec3Q> uvw, const FaceTransitions& tr);

}  // namespace hexc
