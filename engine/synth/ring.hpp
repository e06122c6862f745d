#pragma once
/// ring_model: a structured seamless map of an annular solid whose one block is toroidal — the test
/// input for block splitting (build/split_blocks.hpp). Cells (i, j, k) for i < radial, j < sectors,
/// k < layers; vertex (i, j, k) sits at radius r0 + i·(r1 - r0)/radial, angle 2πj/sectors, height
/// k·height/layers. Each cell is 6 tets (the Kuhn split along its (0,0,0)-(1,1,1) diagonal).
///
/// Charts: uvw = (i, j, k), integers, so doubles are exact. The cells of the last sector (j = sectors-1)
/// give their corners at angle 0 the value v = sectors, so across the seam at angle 0 the charts differ by
/// the translation (0, sectors, 0): walking once round the hole, the chart comes back shifted by
/// L = sectors along v. Every tet is positive in XYZ and UVW (cylindrical coordinates are right-handed).
///
/// Walls: the boundary faces; with `self_adjacent`, also the faces of the meridional plane at angle 0,
/// so the block does not close up through the chart but touches itself across that wall.
/// Expected complex after splitting (toroidal: cut twice; self-adjacent: cut once): 2 blocks, 10 patches,
/// 16 arcs, 8 nodes.
#include <cstdint>
#include <vector>

#include "mesh/tet_mesh.hpp"

namespace hexc::synth {

struct RingOptions {
    std::uint32_t sectors = 12;  ///< >= 6 (fewer make the straight-edged cells too flat to stay positive)
    std::uint32_t radial = 2;    ///< >= 1
    std::uint32_t layers = 2;    ///< >= 1
    double r0 = 1.0, r1 = 2.0, height = 1.0;
    bool self_adjacent = false;  ///< one extra wall across the ring at angle 0
};

struct RingModel {
    TetMesh mesh;                 ///< tet_uvw = the charts above
    std::vector<HalfFace> walls;  ///< one half-face per wall face, increasing (boundary faces included)
};

/// Throws std::invalid_argument for bad options. Deterministic; O(cells).
[[nodiscard]] RingModel ring_model(const RingOptions& opt);

}  // namespace hexc::synth
