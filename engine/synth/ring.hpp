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
/// Twist (a screw round the loop): with `twist` = q in 1..3 quarter turns the square cross-section
/// (radial == layers == n, cells of side (r1 - r0)/n, `height` ignored) turns by q·90°/sectors per sector
/// about its centre line (q = 3 by -90°/sectors: the same seam with less shear), so the corner (i, sectors, k) of the last sector is the vertex (n - k, 0, i) of
/// the first one (for q = 1; q times for q). The seam's transition is then the screw
/// (u, v, w) -> (n - w, v - sectors, u) (q = 1): a quarter turn about the loop axis v plus the period
/// along it. Geometry and charts twist together, so every tet stays positive.
///
/// Walls: the boundary faces; with `self_adjacent`, also the faces of the meridional plane at angle 0,
/// so the block does not close up through the chart but touches itself across that wall; with
/// `cross_walls`, also the faces on the chart planes u = radial/2 and w = layers/2 (both even), which
/// split the cross-section into 4 quadrant tubes. With twist q the seam sends each quadrant tube on to the
/// one q quarter turns further, so the tubes join up: q = 0 four toroidal tubes of one lap; q odd one
/// block of four laps (touching itself across the cross walls); q = 2 two blocks of two laps, each in
/// two opposite quadrants round the centre line, so each touches itself along that line (an arc) and
/// nowhere across a wall face.
/// Shell: the layers wrap round a tube as the sectors wrap round the hole: vertex (i, j, k) sits at
/// distance r0 + i·(r1 - r0)/radial from a centre circle of radius 2·r1, at angle 2πk/layers round it
/// (height ignored); the last layer's corners take w = layers, so the one block has two loops, with the
/// holonomies (0, sectors, 0) and (0, 0, layers). Walls: the inner and outer tube surfaces.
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
    std::uint32_t twist = 0;     ///< quarter turns of the cross-section round the loop, 0..3 (> 0: radial == layers)
    bool cross_walls = false;    ///< walls on u = radial/2 and w = layers/2 (both even)
    bool shell = false;          ///< the layers wrap round a tube: a thick torus shell (layers >= 6, no other option)
};

struct RingModel {
    TetMesh mesh;                 ///< tet_uvw = the charts above
    std::vector<HalfFace> walls;  ///< one half-face per wall face, increasing (boundary faces included)
};

/// Throws std::invalid_argument for bad options. Deterministic; O(cells).
[[nodiscard]] RingModel ring_model(const RingOptions& opt);

}  // namespace hexc::synth
