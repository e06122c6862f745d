#pragma once
/// check_tmesh: the exhaustive, O(complex) validator of the T-mesh structure of paper Sec. 3.3 on the
/// abstract complex alone (no mesh, no embedding: check_embedding's business). Never called by the
/// operators; tests, fuzzers and `--check` call it.
///
/// Conventions it checks against (complex/complex.hpp): halfpatch 2p+0's cycle has its right-hand normal
/// pointing out of patch_block[p][0]; patch_side_dir is in that block's frame, so a patch's outward
/// normal from block 0 is dir[0] x dir[1]. BlockFrame::side_patches[s] is the side whose outward normal
/// is Dir(s) (+U -U +V -V +W -W); edge runs are halfarcs in + axis order. Each block has its own frame:
/// a direction d of patch_block[p][0] is rotate(patch_rotation[p], d) in patch_block[p][1] (one hook,
/// across_patch in check_tmesh.cpp).
///
/// Rules (each violation names the rule and the cells). Phase 1 makes ids safe to follow; when it finds
/// anything, the later phases do not run.
///   store.size       the per-cell arrays of each kind have one size
///   arc.node         both end nodes of every arc are node ids
///   patch.arc        a patch cycle is non-empty and names arc ids
///   patch.block      patch_block holds block ids or NONE, at least one block, and a boundary patch has
///                    its block on side 0 ({b, NONE}); patch_rotation is a cube rotation id, the
///                    identity on a boundary patch
///   patch.sides      patch_side_begin: 4 distinct indices into the cycle, in cyclic order
///   block.corner     the 8 corners are node ids
///  Phase 2: incidence and the T-mesh structure
///   patch.cycle      consecutive halfarcs of a patch cycle chain head to tail, the last into the first
///   block.patches    block_patches[b] holds exactly the halfpatches h with halfpatch_block(h) == b, once
///   patch.dirs       side directions are set, adjacent sides perpendicular, side k+2 = -side k (so a
///                    patch has exactly 4 sides on two axes and turns exactly at its 4 corners)
///   arc.used         every arc is on some patch cycle
///   node.used        every node ends some arc
///   incidence.up     node_halfarcs and arc_patches equal a recount from arc_node and patch_arcs
///   arc.dir          every patch of a block that contains an arc gives it the same direction in that
///                    block's frame (a patch of two blocks gives it to both, through its transition);
///                    with the closedness of a block's boundary this is what makes the 4 sides of every
///                    patch meet only at corners
///   block.edge       each of the 12 edge runs (ids valid) is non-empty, chains head to tail from its low
///                    corner to its high corner, runs along + its axis in the block's frame, and
///                    edge_nodes are its interior nodes (each once)
///   block.side       side_patches (ids valid) lists every halfpatch of the block exactly once, on the side
///                    its outward normal names, and no side is empty
///   block.tiling     a side's patches tile it: the boundary of their union (interior arcs cancel in
///                    pairs, nothing else repeats) is exactly the side's 4 edge runs, counter-clockwise
///                    about the outward normal; side_arcs are the cancelled (T-junction) arcs and
///                    side_nodes the nodes of the side's patches off its edges (ids valid, each once)
///  Phase 3: the quantization (require_quantization or after_collapse)
///   quant.unset      every arc has a length
///   quant.negative   no length is negative
///   quant.patch      opposite sides of every patch have equal sums
///   quant.block      the 4 parallel edge runs of every block along each axis have equal sums
///  Phase 4: after the collapses (after_collapse)
///   zero.arc         no arc has length 0
///   zero.patch       no patch side sums to 0 (zero area)
///   zero.block       no block edge run sums to 0 (zero volume)
///  Deleted cells (flag_dead, left by the collapses until compaction) are skipped; naming one is
///   dead.ref         a live cell refers to a deleted one
#include <span>
#include <string>
#include <vector>

#include "check/check_topology.hpp"
#include "complex/complex.hpp"

namespace hexc {

struct TMeshCheckOptions {
    bool all = false;                   ///< collect every violation instead of stopping at the first
    bool require_quantization = false;  ///< run phase 3 (else arc_length is not looked at)
    bool after_collapse = false;        ///< run phases 3 and 4: the quantization must be free of zeros
    /// A complex in the middle of the collapse (engine/collapse): patch sides, block edge runs and block
    /// sides of length zero may be empty (an empty edge run joins its two corners into one node), and the
    /// two edge runs of a side of zero width may hold the same arcs both ways.
    bool degenerate = false;
};

/// Returns no violation when the complex is a valid T-mesh (under the options).
/// Cost: O(cells + total cycle and frame length + n_arcs); one n_arcs-sized scratch array.
[[nodiscard]] std::vector<Violation> check_tmesh(const Complex& c, TMeshCheckOptions opt = {});

/// Every rule name check_tmesh can report, in the order above (tests assert each one fires).
[[nodiscard]] std::span<const char* const> tmesh_rules();

}  // namespace hexc
