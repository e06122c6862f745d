#pragma once
/// Uniform 1:8 ("red") subdivision of every tet: new vertices at the edge midpoints, four corner children
/// and the inner octahedron split into four along one of its three diagonals.
///
///   points of a parent tet: 0..3 its corners, 4 + k the midpoint of local edge k (core/local.hpp)
///
///              3                    child i (i = 0..3): corner i and the midpoints of its three edges,
///             /|\                     in the parent's local order (corner j != i replaced by the
///           e2 | e5                   midpoint of edge (i, j)), so it has the parent's orientation and
///           /  e4  \                  its face j (j != i) lies in the parent's face j
///          0 --|-- 2                children 4..7: the octahedron of the six midpoints, split along the
///           \ e1  /                   diagonal d joining the midpoints of edges d and 5 - d (d = 0..2)
///           e0 | e3                   into (P, Q, r_i, r_i+1) around it
///             \|/
///              1
///
/// Every child is the image of a fixed sub-tet of the reference tet under the parent's affine map, so in
/// exact arithmetic a positive parent has positive children in every chart, whatever the diagonal; only
/// rounding of the midpoints' doubles can flip one (checked). Faces split canonically into 4 (the midpoints
/// of their edges), so neighbouring parents stay conforming whatever diagonals they pick.
#include <array>
#include <cstdint>
#include <vector>

#include "core/local.hpp"
#include "mesh/tet_mesh.hpp"

namespace hexc {

namespace subdiv {

/// The point (0..9, see above) at local corner i of child c (0..7) of a parent split along diagonal d.
/// Every child is positively oriented (checked on the reference tet when the table is built).
[[nodiscard]] const std::array<std::array<std::array<std::uint8_t, 4>, 8>, 3>& child_points();

/// Where sub-triangle s of the parent's face lf lies: s = 0..2 is the corner triangle at the face's
/// vertex face_vert[lf][s], s = 3 the middle one (the midpoints of the face's three edges). The half-face
/// (child, lf) of that child is on the parent's face, oriented the same way (outward of the parent).
struct ChildFace {
    std::uint8_t child, lf;
};
[[nodiscard]] const std::array<std::array<std::array<ChildFace, 4>, 4>, 3>& child_faces();

/// The point (0..9) a sub-triangle's corner is: sub_triangle_points[lf][s][j] is corner j of sub-triangle s
/// of face lf, in the cycle of the parent's half-face (face_vert[lf]), so every sub-triangle keeps its
/// orientation.
[[nodiscard]] const std::array<std::array<std::array<std::uint8_t, 3>, 4>, 4>& sub_triangle_points();

}  // namespace subdiv

/// The result of subdivide_1to8.
///   vertices  0..V-1: the parent's (same ids, same positions); V + e: the midpoint of parent edge e,
///             0.5 * (p_a + p_b) in double (symmetric in a and b, so both sides of a face agree)
///   tets      8t + c: child c of parent tet t, corners by subdiv::child_points()[diagonal[t]][c]
///   uvw       each child corner in its parent's chart (charts differ per tet; never per vertex): corners
///             copied, midpoints 0.5 * (u_a + u_b) rounded in double — callers with exact charts
///             overwrite them
///   edges     numbered by TetMesh::from_arrays (sorted vertex pairs: deterministic)
struct Subdivision {
    TetMesh mesh;
    std::vector<std::uint8_t> diagonal;  ///< per parent tet: 0..2
    std::uint32_t n_parent_verts = 0;    ///< V: the first midpoint vertex
    /// Parents whose shortest diagonal gave a child that rounding made flat or inverted in XYZ, so a longer
    /// one was taken.
    std::uint32_t n_diagonal_fallbacks = 0;
};

/// One level of 1:8 subdivision. The diagonal of each parent is the shortest in XYZ (between the stored
/// midpoints) whose four children are strictly positive (exact orient3d on the doubles); ties go to the
/// lowest d, so the output is a function of the input alone.
/// Pre: m is compact (no dead elements: compact() first) and 8 T tets fit the 32-bit half-face ids;
/// throws std::invalid_argument otherwise. Throws MeshError naming the parent tet when rounding the
/// midpoints makes a corner child, or the children of every diagonal, flat or inverted in XYZ.
/// Post: T' = 8 T, V' = V + E, E' = 2 E + 3 F + T, F' = 4 F + 8 T; the listener is not copied.
/// Cost: O(T) for the children plus TetMesh::from_arrays (O(T log T) sorts of the face and edge keys);
/// peak memory ≈ the child mesh + 136 B per child tet of construction keys.
[[nodiscard]] Subdivision subdivide_1to8(const TetMesh& m);

}  // namespace hexc
