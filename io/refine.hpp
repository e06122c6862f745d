#pragma once
/// Uniform 1:8 refinement of a whole .hexex model: the mesh by engine/mesh/subdivide.hpp, plus what the
/// file carries on top of it — exact charts, walls, features. This is how the paper's scale (millions of
/// tets) is reached from the 1–8 thousand tets of the shared samples.
///
///   exact charts  every child corner's exact value in its parent's chart: a parent corner, or the average
///                 of two (per tet, never per vertex: charts differ across faces with transitions); the
///                 doubles are their nearest doubles. Without exact values (ReadOptions::keep_exact off)
///                 the midpoints are the rounded doubles 0.5 (u_a + u_b).
///   walls         each wall triangle becomes its 4 sub-triangles, in the order and orientation given
///                 (corner at a, at b, at c, then the middle), with the parent's dist
///   features      feature vertices stay (ids are kept); a feature edge becomes its 2 halves, a feature face
///                 its 4 sub-faces (corner triangles in the half-face's cycle order, then the middle)
///
/// Every child is checked strictly positive in XYZ (exact orient3d on the rounded midpoints) and in UVW
/// (exactly, on the rationals). The output is a function of the input alone (no hashing, no threads), and
/// reads back from write_hexex's text to the same model.
#include <cstdint>
#include <vector>

#include "io/hexex.hpp"

namespace hexc::io {

/// What one level did.
struct RefineLevel {
    std::uint32_t tets = 0, verts = 0;     ///< the child mesh's counts
    std::uint64_t rational_tokens = 0;     ///< exact parameters that are no double (written as num/den)
    std::uint32_t diagonal_fallbacks = 0;  ///< Subdivision::n_diagonal_fallbacks
    std::uint32_t uvw_rounding_flat = 0;   ///< children positive exactly but flat/inverted in their doubles
    double seconds = 0;                    ///< wall time of the level
    double cpu_seconds = 0;                ///< process CPU time of the level (std::clock)
};

/// The tet count after `levels` levels of 1:8: tets * 8^levels (saturating at UINT64_MAX).
[[nodiscard]] std::uint64_t refined_tet_count(std::uint64_t tets, std::uint32_t levels);

/// The largest tet count a TetMesh can hold (its half-face ids are 32-bit).
[[nodiscard]] std::uint64_t max_tets();

/// One level of 1:8 refinement of `model`.
/// Pre: the model is one write_hexex accepts (compact mesh, exact_uvw empty or 4 per tet and consistent,
/// walls/wall_hf/wall_dist of one size, live feature ids); throws std::invalid_argument otherwise, and
/// std::runtime_error naming the tet when rounding makes a child flat or inverted (XYZ, or UVW without
/// exact values) or a child is not positive in its exact chart (impossible for a positive parent).
/// Post: T' = 8T, V' = V + E; walls x4, feature edges x2, feature faces x4, feature vertices unchanged;
/// has_walls/has_features as given; corner_rational counts each corner's parameters that are no double.
/// Cost: O(T) plus the child mesh's construction (subdivide_1to8); GMP work for exact values only where
/// the average of two doubles is not a double. Memory: the child model (~1.35 kB per child tet with exact
/// values, ~190 B without) next to the parent.
[[nodiscard]] HexexModel refine_once(const HexexModel& model, RefineLevel* stats = nullptr);

/// `levels` levels, each freeing its parent before the next (peak ≈ the last two levels, i.e. 9/8 of the
/// result). Throws std::invalid_argument when refined_tet_count exceeds max_tets(), before any work.
/// `stats`, if given, gets one entry per level.
[[nodiscard]] HexexModel refine(HexexModel model, std::uint32_t levels, std::vector<RefineLevel>* stats = nullptr);

}  // namespace hexc::io
