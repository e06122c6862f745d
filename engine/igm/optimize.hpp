#pragma once
/// Optional global optimisation of an assembled integer-grid map for lower distortion (issue 8; Rabinovich
/// et al. 2017, "Scalable Locally Injective Mappings": the symmetric Dirichlet energy with a line search
/// that never lets a tet flip).
///
/// compute_igm maps every block with its patches' 2D maps fixed, so the distortion a patch's Tutte map
/// leaves next to it stays. Here the variables are every block-interior vertex (3 coordinates in its
/// block's frame) and every patch-interior vertex (its (s, t) on the patch's integer rectangle, read by
/// both incident blocks through their integer side maps, so the blockwise maps keep stitching); nodes and
/// arc vertices stay, so every integer constraint holds. The energy, over the tets of the bijective blocks,
///     E = Σ_t vol(R_t) · (‖J_t‖² + ‖J_t⁻¹‖²) / 6,   J_t = P_t R_t⁻¹,
/// with P_t the tet's edge vectors in the map and R_t its XYZ edge vectors scaled by the block's
/// (cuboid volume / XYZ volume)^(1/3); E/Σvol is 1 for a map that is a uniform scaling of the XYZ shape
/// (each J a rotation) and grows without bound as a tet flattens, so a map that starts positive stays
/// positive. L-BFGS; the line search starts below the first step at which any tet's det P reaches 0 (the
/// smallest positive root of a cubic per tet) and backtracks to an Armijo decrease.
/// A block whose map is not bijective keeps its map, and so do the patch vertices next to it.
#include <cstdint>

#include "igm/igm.hpp"

namespace hexc::igm {

struct DistortionOptions {
    std::uint32_t max_iterations = 1000;  ///< L-BFGS iterations
    double rel_tolerance = 1e-7;         ///< stop when an iteration lowers E by less than this share
};

struct DistortionStats {
    double energy_before = 0, energy_after = 0;  ///< E / Σ vol(R) (1 at a uniform scaling)
    std::uint32_t iterations = 0;
    std::uint32_t variables = 0;  ///< free vertices (block interior + patch interior)
    bool reverted = false;        ///< the exact check found an inverted tet and the map was put back
    double seconds = 0;
};

/// Pre: map = compute_igm(...). Post: every block that was bijective still is (exact orient3d; else the
/// whole map is put back and stats.reverted set), the patch maps' (s, t) and the blocks' positions of the
/// same vertex agree through the side maps, nodes and arc vertices unchanged. Deterministic (sequential).
/// Cost: iterations · O(tets).
DistortionStats optimize_distortion(IntegerGridMap& map, const DistortionOptions& opt = {});

/// The symmetric Dirichlet energy of one tet and its gradient with respect to the map positions u of its
/// corners (for tests): pre det R > 0; returns +inf (gradient untouched) when det P <= 0.
double symmetric_dirichlet(const std::array<Vec3, 4>& u, const std::array<Vec3, 4>& ref, std::array<Vec3, 4>* grad);

}  // namespace hexc::igm
