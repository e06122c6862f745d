#pragma once
/// The exact charts of a tet mesh and the transitions across its faces (REFERENCE-NOTES §2.2).
///
/// A chart value is per tet corner (TetMesh::tet_uvw: 4 per tet slot). Decisions that depend on chart
/// values (transitions, singular edges, wall normals, block boxes) are made on exact rationals: the
/// samples' rationals rounded to double do not satisfy R x + t = y. Where only doubles exist (generated
/// meshes, hand-made tests), each double is taken as the rational it is exactly.
#include <gmpxx.h>

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/exact.hpp"
#include "mesh/tet_mesh.hpp"
#include "param/transition.hpp"

namespace hexc {

/// Input the seamless map cannot be: what() names the element and the rule.
struct ParamError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// The exact chart, 4 corners per tet slot. `exact` when non-empty (Pre: 4 * tet_capacity entries, the
/// values tet_uvw rounds, canonical: GMP compares only canonical rationals correctly), else tet_uvw's
/// doubles as rationals. Throws ParamError for a wrong size.
/// Cost: O(T) rational copies.
[[nodiscard]] std::vector<Vec3Q> exact_charts(const TetMesh& m, std::span<const Vec3Q> exact = {});

/// q rounded to the nearest double, ties to even (mpq_class::get_d truncates toward zero).
/// Pre: |q| below DBL_MAX. Cost: a few rational comparisons.
[[nodiscard]] double round_to_double(const mpq_class& q);
[[nodiscard]] Vec3 round_to_double(const Vec3Q& x);

/// "tet 17 face 2 (vertices 1 2 3)".
[[nodiscard]] std::string face_name(const TetMesh& m, HalfFace h);
/// "edge 5 (vertices 3 8)".
[[nodiscard]] std::string edge_name(const TetMesh& m, Edge e);

/// The transition across every interior face, stored sparsely: identity faces cost one index.
class FaceTransitions {
public:
    /// Maps tet_of(h)'s chart to the chart of the tet across h (y = R x + t at the shared vertices); the
    /// identity on the boundary and where the charts agree. O(1).
    [[nodiscard]] const Transition& at(HalfFace h) const {
        const std::uint32_t i = hf_index_[h.v];
        return i == NONE ? identity_ : list_[i];
    }
    [[nodiscard]] bool is_identity(HalfFace h) const { return hf_index_[h.v] == NONE; }
    /// Faces with a non-identity transition.
    [[nodiscard]] std::uint32_t n_faces() const { return static_cast<std::uint32_t>(faces_.size()); }
    /// The lower half-face of each such face, increasing.
    [[nodiscard]] const std::vector<HalfFace>& faces() const { return faces_; }

private:
    friend FaceTransitions face_transitions(const TetMesh& m, std::span<const Vec3Q> uvw);
    std::vector<std::uint32_t> hf_index_;  ///< per half-face: index into list_, NONE for the identity
    std::vector<Transition> list_;
    std::vector<HalfFace> faces_;
    Transition identity_;
};

/// Fits every interior face's transition exactly from its three vertices' values in both tets.
/// Pre: uvw = exact_charts(m, ...). Throws ParamError naming the first face (by increasing half-face)
/// whose charts no cube rotation + translation relates. Cost: O(T) fits; 4 bytes per half-face plus the
/// non-identity transitions.
[[nodiscard]] FaceTransitions face_transitions(const TetMesh& m, std::span<const Vec3Q> uvw);

/// The three corner values of face h in tet t's chart (t = tet_of(h) or the tet across h), in h's
/// vertex order. Copies (allocates); same_face_uvw first where the answer is mostly "equal".
[[nodiscard]] std::array<Vec3Q, 3> face_uvw(const TetMesh& m, std::span<const Vec3Q> uvw, HalfFace h, Tet t);

/// Whether face h's three vertices have equal values in the charts of tets t and u (both containing the
/// face). No copies: the common case of identical charts costs nine rational comparisons.
[[nodiscard]] bool same_face_uvw(const TetMesh& m, std::span<const Vec3Q> uvw, HalfFace h, Tet t, Tet u);

}  // namespace hexc
