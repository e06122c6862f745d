#pragma once
/// The blockwise integer-grid map (paper Sec. 7.2, 8.2 "Mapping"; REFERENCE-NOTES §5) of a quantized
/// T-mesh complex without zero elements: every block's tets mapped into its integer cuboid so that the
/// blockwise maps agree on shared patches, arcs and nodes.
///
///   1. refine_forced_degeneracies: split the mesh edges that boundary conditions would force flat — an
///      edge off the arcs whose two ends lie on one patch side, an edge off the patches whose two ends lie
///      on one block side plane, an interior face whose three edges lie on patches and whose corners lie on
///      one block side plane, an interior edge of a tet whose four (fixed) corners would map inverted
///      or flat. Done on a copy of the mesh (the caller's model is untouched); none occur on seamless
///      inputs without zero elements, so there is usually no copy.
///   2. nodes: per block, integer positions by a BFS over the halfarcs of its patches (corner 0 at the
///      origin, the next node at + length · direction; directions from the patch sides in the block's
///      frame, quantize/block_geometry.hpp, not from the chart: after a collapse arcs need not follow a
///      chart axis); a conflict is an invalid quantization.
///   3. arcs: vertices at fractions of the arc's cumulative XYZ length between the end nodes.
///   4. patches: the patch's integer rectangle [0,A]×[0,B] in its own coordinates (s along side 0, t along
///      side 1, so halfpatch 0's triangles are counter-clockwise), boundary from the arcs, interior by a
///      2D Tutte embedding with mean-value weights (positive) taken from the patch's chart shape scaled onto
///      the rectangle (its normal coordinate kept, so faces of absorbed zero patches do not project flat), so the map is exactly that shape where the quantization keeps proportions. One map per patch; each incident
///      block reads it through the integer affine map (origin, e_s, e_t) of its own frame, so both blocks
///      see the same patch map and the blockwise maps stitch. Where the mean-value map folds triangles
///      (double precision, chart triangles orders of magnitude apart after a collapse) it is solved again with uniform
///      weights, kept if it folds fewer. A patch that still folds, or has triangles whose chart shape has
///      under 1% of the area of their XYZ triangle at the rectangle's scale (collapsed), is untangled in 2D
///      (the same energy, boundary fixed) against the chart shapes, XYZ shapes where collapsed; kept only if
///      it folds fewer triangles or as few and lifts the least mapped/reference area ratio.
///   5. blocks (in parallel, one block per task, deterministic): interior vertices by a 3D Tutte embedding
///      (uniform weights, SimplicialLDLT); then the foldover-free untangling of Garanzha et al. 2021:
///      minimise Σ vol_ref · [(1-θ)‖J‖²/χ^{2/3} + θ(det J² + 1)/χ], χ(D, ε) = (D + √(ε² + D²))/2, over the
///      interior vertices with L-BFGS, shrinking ε by the paper's rule; J is measured against the tet's
///      shape in the block chart scaled per axis to the cuboid (the ideal map is then close to affine), or,
///      for a tet with under 1% of its XYZ volume at the cuboid's scale (flat in the chart after a
///      collapse), its XYZ shape at that scale. When L-BFGS stalls with tets inverted, vertex sweeps
///      follow: each free vertex of an inverted tet untangled on its own star (local ε, Newton), then moved
///      to the Chebyshev centre of its star's positivity half-spaces where that makes the star positive.
///      A block left inverted is untangled once more with equal weights (every reference the regular tet of
///      the mean volume): the chart-volume weights all but ignore the tiny tets a collapse's refinement
///      leaves; the result is kept only where it has fewer inverted tets.
///      The untangler returns its best round (fewest non-positive tets, the start included) and stops
///      after IgmOptions::stall_rounds rounds without progress (twice that once it has made some), so it
///      never leaves a block worse than Tutte.
///      Bijectivity (every tet positive, exact orient3d) is recorded after Tutte and after untangling.
///      A block then left with at most IgmOptions::local_max_inverted tets inverted goes to the block-local
///      stage (refine_block_locally): projected Newton around them, splitting their edges in the block's
///      own tet list where they stay inverted; kept only if it makes the block bijective.
///   6. a block still inverted is refined (every edge off the patches between fixed vertices in the block;
///      at inverted tets without one, such faces, else the longest interior edge, else the tet; on the
///      copy) and mapped again, up to max_refinements times; the other blocks keep their maps.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "complex/complex.hpp"
#include "complex/embedding.hpp"
#include "core/predicates.hpp"
#include "mesh/tet_mesh.hpp"

namespace hexc::igm {

using IVec3 = std::array<std::int64_t, 3>;
using Vec2 = Eigen::Vector2d;

/// An arc's vertices from arc_node[a][0] to arc_node[a][1] with their fractions of its length.
struct ArcMap {
    std::vector<Vert> verts;
    std::vector<double> frac;  ///< 0 at the first vertex, 1 at the last, non-decreasing
    std::vector<Vec3> xyz;
};

/// A patch mapped onto [0,len_s]×[0,len_t].
struct PatchMap {
    std::int64_t len_s = 0, len_t = 0;
    std::vector<Vert> verts;                      ///< sorted
    std::vector<Vec2> st;
    std::vector<Vec3> xyz;
    std::vector<std::array<std::uint32_t, 3>> tris;  ///< halfpatch 0's faces, local indices, counter-clockwise
    std::uint32_t inverted = 0;                   ///< triangles not strictly counter-clockwise (exact)
    std::uint8_t optimised = 0;                   ///< 1: the 2D untangler's map replaced Tutte's (collapsed triangles)
};

/// The integer affine map of a patch's (s, t) into a block's frame: origin + s·es + t·et.
struct SideMap {
    Patch patch;
    IVec3 origin{}, es{}, et{};
};

/// One block's map into its cuboid [0,size_u]×[0,size_v]×[0,size_w].
struct BlockMap {
    IVec3 size{};
    std::vector<Vert> verts;                       ///< sorted mesh vertices of the block's closure, then NONE per
                                                   ///< vertex of the block-local stage (refine_block_locally)
    std::vector<Vec3> igm, xyz;                    ///< per local vertex
    std::vector<std::uint8_t> fixed;               ///< 1: on the block's boundary (node, arc or patch)
    std::vector<std::array<std::uint32_t, 4>> tets;  ///< local vertex indices, mesh order (positive in XYZ), then
                                                     ///< the block-local stage's children
    std::vector<std::pair<Node, IVec3>> nodes;     ///< node positions in the frame, sorted by node
    std::vector<SideMap> sides;                    ///< one per halfpatch facing the block
    // ---- report ----
    std::uint32_t free_verts = 0;
    std::uint32_t inverted_tutte = 0, inverted_final = 0;  ///< tets not strictly positive (exact orient3d)
    std::uint32_t untangle_rounds = 0;
    std::uint32_t refinements = 0;  ///< times the block was refined where it stayed inverted and mapped again
    std::uint32_t local_splits = 0; ///< edges split in the block's own tet list by the block-local stage
    [[nodiscard]] bool bijective() const { return inverted_final == 0; }
};

struct IgmOptions {
    unsigned threads = 0;           ///< 0: std::thread::hardware_concurrency(); results do not depend on it
    bool untangle = true;           ///< run the optimisation after Tutte (always, also on bijective maps)
    std::uint32_t max_rounds = 40;  ///< outer ε rounds of the untangler
    std::uint32_t max_lbfgs = 1000; ///< L-BFGS iterations per round
    double theta = 0.1;             ///< shape vs volume weight of the Garanzha energy
    /// Rounds without fewer non-positive tets after which the untangler stops (twice as many once it has
    /// made progress) and returns the best round's positions: a block stuck where Tutte left it otherwise
    /// spends every round and ends worse.
    std::uint32_t stall_rounds = 5;
    /// ε rounds of vertex-by-vertex Newton sweeps after L-BFGS stalls with tets inverted (0: none).
    std::uint32_t vertex_rounds = 20;
    /// Times a block that stays inverted is refined at its inverted tets and mapped again.
    std::uint32_t max_refinements = 4;
    /// The block-local stage (refine_block_locally in igm.cpp) on a block the untanglers leave with at most
    /// this many tets inverted (0: never): projected Newton around them, splitting their edges off the
    /// boundary in the block's own tet list and solving again, up to local_passes times.
    std::uint32_t local_max_inverted = 30;
    std::uint32_t local_passes = 6;
    /// The stage's Newton: ε rounds, steps per round, rings of free vertices around the inverted tets.
    std::uint32_t newton_rounds = 30;
    std::uint32_t newton_iters = 8;
    std::uint32_t newton_rings = 3;
};

struct IntegerGridMap {
    std::vector<ArcMap> arcs;
    std::vector<PatchMap> patches;
    std::vector<BlockMap> blocks;
    std::uint32_t splits = 0;  ///< edges / tets split by refine_forced_degeneracies

    [[nodiscard]] std::uint32_t bijective_blocks() const;
    [[nodiscard]] std::uint32_t bijective_blocks_after_tutte() const;
    [[nodiscard]] double bijective_blocks_percent() const;
};

/// Computes the map. Pre: `cx` is a valid T-mesh complex embedded by `emb` in `m` (check_tmesh,
/// check_embedding), tet_uvw in block charts (build_complex), every arc_length >= 1 and the quantization
/// valid. Throws std::invalid_argument for zero or unset lengths ("arc 4 has length 0: zero elements ..."),
/// std::runtime_error naming the block/patch/node when the quantization is inconsistent with the frames.
/// Deterministic for any thread count.
[[nodiscard]] IntegerGridMap compute_igm(const TetMesh& m, const Embedding& emb, const Complex& cx,
                                         const IgmOptions& opt = {});

/// The number of arcs with length 0 (zero elements need collapse first). Throws std::invalid_argument
/// naming the first arc without a length.
[[nodiscard]] std::uint32_t zero_arcs(const Complex& cx);

// ---- building blocks, exposed for tests ----

/// Edges (or, with no interior edge, tets) whose mapping the boundary conditions force degenerate
/// (rules of step 1). Pre: as compute_igm. Returned sorted.
struct Degeneracies {
    std::vector<Edge> edges;
    std::vector<HalfFace> faces;
    std::vector<Tet> tets;
    [[nodiscard]] bool empty() const { return edges.empty() && faces.empty() && tets.empty(); }
};
[[nodiscard]] Degeneracies forced_degeneracies(const TetMesh& m, const Embedding& emb, const Complex& cx);

/// Garanzha et al.'s untangler on one tet mesh with fixed vertices: positions `x` (in/out), reference
/// shapes `ref` (4 corners per tet, positive), `fixed[v]` nonzero for fixed vertices. Returns the rounds
/// run. When L-BFGS stalls with tets inverted, IgmOptions::vertex_rounds rounds of vertex sweeps follow
/// (each free vertex of an inverted tet untangled on its own star, then placed at the Chebyshev centre of
/// its star where that makes the star positive). Post: x changed only at free vertices; x is the round's
/// result with the fewest tets of det J <= 0 (floating point), the start counting as round -1, so the
/// untangler never returns more of them.
std::uint32_t untangle(std::vector<Vec3>& x, const std::vector<std::array<std::uint32_t, 4>>& tets,
                       const std::vector<std::array<Vec3, 4>>& ref, const std::vector<std::uint8_t>& fixed,
                       const IgmOptions& opt);

/// The block-local stage of compute_igm (step 5, last): on a block left with tets inverted, projected
/// Newton around them (equal-weight references), then while tets stay inverted the longest edge off the
/// block's boundary of each is split at its midpoint in bm's own tet list (map and XYZ) and Newton runs
/// again, up to IgmOptions::local_passes times. Pre: bm as compute_igm leaves it (fixed boundary
/// positions, tets positive in XYZ). Post: either bm is bijective, its tets and vertices extended
/// (appended vertices: verts NONE, fixed 0, XYZ the edge midpoint; local_splits set), or bm is unchanged.
/// Returns whether bm is bijective.
bool refine_block_locally(BlockMap& bm, const IgmOptions& opt);

/// Tets of `tets` at positions `x` that are not strictly positive (exact orient3d).
[[nodiscard]] std::uint32_t count_inverted(const std::vector<Vec3>& x,
                                           const std::vector<std::array<std::uint32_t, 4>>& tets);

}  // namespace hexc::igm
