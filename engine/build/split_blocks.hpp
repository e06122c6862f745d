#pragma once
/// Splitting toroidal and self-adjacent blocks before the complex is built (REFERENCE-NOTES §2.6), at the
/// level of the input model: tets, exact per-corner charts, walls and features as vertex tuples.
///
/// A toroidal block (its chart does not close up: the holonomy along a loop through the block is a
/// translation by L along one block axis, possibly with a rotation about that axis) is cut by the
/// iso-surface {axis coordinate ≡ c mod L}; a self-adjacent block (a wall with the block on both sides, or a
/// vertex with two values in the block chart) by {axis coordinate = c} for c strictly between the two
/// sides. Cutting = splitting every edge of the block's tets that the plane crosses at the exact rational
/// crossing (every tet around the edge, inside or outside the block, is split in two, each in its own
/// chart: chart maps are affine, so the crossing is the same point in all of them), then marking the
/// block's faces that lie in the plane as walls. Walls, feature edges and feature faces through a split
/// edge are split with it. A torus cut once is a block touching itself across the cut, so the caller
/// (build_complex with BuildOptions::split_blocks) rebuilds and cuts again until no block is toroidal or
/// self-adjacent.
///
/// The iso-value is chosen among the axis values of the block's vertices, so the plane passes through
/// vertices where it can: the candidate crossing the fewest edges, ties to the one nearest the middle of
/// the admissible interval (toroidal: the smallest value in [0, L)). XYZ positions of new vertices are
/// interpolated in double at the rational parameter rounded to nearest.
#include <gmpxx.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/exact.hpp"
#include "mesh/tet_mesh.hpp"

namespace hexc {

/// A tet mesh as plain arrays with exact charts, walls and features by vertex ids (any order).
struct SeamlessArrays {
    std::vector<Vec3> pos;
    std::vector<std::array<std::uint32_t, 4>> tets;
    std::vector<Vec3Q> uvw;  ///< 4 per tet, each tet in its own chart (any chart related by a cube transition)
    std::vector<std::array<std::uint32_t, 3>> walls;
    std::vector<std::uint32_t> feature_verts;
    std::vector<std::array<std::uint32_t, 2>> feature_edges;
    std::vector<std::array<std::uint32_t, 3>> feature_faces;
    std::vector<std::uint8_t> in_block;  ///< per tet: 1 for the tets of the block being split
};

/// What a split did.
struct SplitResult {
    mpq_class iso;                 ///< the iso-value c
    std::uint32_t edges_split = 0;
    std::uint32_t walls_added = 0;
};

/// Where to cut a block: the axis, and either the open interval (lo, hi) of admissible iso-values
/// (self-adjacent: period == 0) or the period L > 0 (toroidal: any c, taken mod L).
struct SplitPlan {
    int axis = 0;
    mpq_class lo, hi, period;
};

/// The iso-value for `plan` (see the header). Pre: in_block marks the block; its tets' charts are the
/// block chart (developed: charts agree across every non-wall face of the block except, for a toroidal
/// block, across the seam where they differ by the holonomy). Throws std::runtime_error when an edge of the
/// block spans a whole period. Cost: O(T_block log T_block) rational comparisons.
[[nodiscard]] mpq_class choose_iso_value(const SeamlessArrays& a, const SplitPlan& plan);

/// Cuts the block at iso-value c (mod plan.period when > 0). Post: no tet of the block has corners on both
/// sides of a plane {x[axis] = c + kL}; its faces in such a plane are walls (added once); every split edge
/// is replaced by two edges through the new vertex (appended to pos), in tets, walls and features.
/// Throws std::runtime_error when the charts of two tets disagree on where an edge is crossed.
/// Cost: O(T_block + splits * ring) plus the rational interpolations.
SplitResult split_at_iso_value(SeamlessArrays& a, const SplitPlan& plan, const mpq_class& c);

}  // namespace hexc
