#pragma once
/// Transitions between neighbouring tet charts (REFERENCE-NOTES §2.2): y = R x + t with R one of the 24
/// orientation-preserving signed axis permutations (the rotation group of the cube) and t a translation.
///
/// The builder compares the charts on the two sides of every interior face through face_chart_relation
/// and nothing else. Today it accepts only `identical`; the extension to real inputs (blocks made
/// transition-free by re-expressing each tet in its block's chart) starts from the `transition` answer.
///
/// NB: the fit works on the doubles of TetMesh::tet_uvw. Identity is decided exactly (equal coordinates); a non-identity rotation is chosen by least residual, as the reference does, because
/// rationals rounded to double do not satisfy R x + t = y exactly. Exact rational transitions: issue 6.
#include <array>
#include <cstdint>

#include "core/ids.hpp"
#include "core/predicates.hpp"
#include "mesh/tet_mesh.hpp"

namespace hexc {

/// Rotation r (0..23) as a signed permutation: (R x)[i] = sign[i] * x[src[i]]. Rotation 0 is the identity.
struct Rotation {
    std::array<std::uint8_t, 3> src;
    std::array<std::int8_t, 3> sign;
};
[[nodiscard]] const std::array<Rotation, 24>& cube_rotations();

struct Transition {
    std::uint8_t rot = 0;  ///< index into cube_rotations()
    Vec3 shift = Vec3::Zero();
    [[nodiscard]] bool is_identity() const { return rot == 0 && shift == Vec3::Zero(); }
    [[nodiscard]] Vec3 apply(const Vec3& x) const;
    /// The rotation part alone (for directions).
    [[nodiscard]] Vec3 rotate(const Vec3& x) const;
};

/// How the chart of tet_of(h) relates to the chart of the tet across h, at the face's three vertices.
struct ChartRelation {
    enum Kind { boundary, identical, transition, mismatch } kind = boundary;
    Transition tr;          ///< maps tet_of(h)'s chart to the other tet's chart (identity unless `transition`)
    double residual = 0.0;  ///< best rotation's summed |R d - d'| over the face's edge vectors
};

/// Pre: h is a half-face of a live tet. Post: `boundary` for a boundary face; `identical` iff the three
/// shared vertices have exactly equal coordinates in both charts; else the best of the 24 rotations
/// (least residual over the face's edge vectors, ties to the lower index) is a `transition` when its
/// residual is within 1e-9 of the face's parametric size, and `mismatch` otherwise.
/// Cost: O(1) (24 rotations × 2 edge vectors at most).
[[nodiscard]] ChartRelation face_chart_relation(const TetMesh& m, HalfFace h);

}  // namespace hexc
