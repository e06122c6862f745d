#pragma once
/// Embedding updates of the collapses (paper Sec. 5.3), run on the complex BEFORE its connectivity update
/// (collapse/connectivity.hpp): each leaves an embedding that is valid for the complex after that update.
/// Each returns "" on success, else why it could not run (then nothing was changed where the reason is a
/// precondition; a failure in the middle says so).
#include <string>

#include "complex/embedding.hpp"
#include "shift/shift.hpp"

namespace hexc::collapse {

/// Pillow-block collapse: patch `vanishing` leaves the embedding (its faces join no patch) and b's tets
/// move to the block beyond it, re-expressed in that block's chart through the patch's transition
/// (flooded from the patch, so the block stays in one chart). No shifting, no refinement. O(|b|).
/// Pre: collapse::can_collapse_pillow_block(cx, b, vanishing) is "".
[[nodiscard]] std::string embed_pillow_block_collapse(TetMesh& m, Embedding& emb, Block b, Patch vanishing,
                                                      ShiftStats& st);

/// Cigar-block collapse: as the pillow-block collapse through b's only patch, then the leftover arcs and
/// nodes (connectivity.hpp: cigar_leftovers) leave the embedding. Pre: can_collapse_cigar_block is "".
[[nodiscard]] std::string embed_cigar_block_collapse(TetMesh& m, Embedding& emb, Block b, ShiftStats& st);

/// Arc collapse: NODEARCPATCHSHIFTs of halfarc h's from-node along the arc, edge by edge, the last one
/// onto the to-node's vertex (the to-node steps off it for that shift and back on after it). `last`: the
/// last successor (App. A.1) when the from-node sits on a critical link that runs along the arc (it takes
/// each traversed edge), else invalid. Pre: collapse::can_collapse_arc(cx, h) is "". A refusal of the
/// first NODEARCPATCHSHIFT leaves everything unchanged; a later failure leaves the node part-way.
/// `untouched` (optional) is set to whether a failure left a valid embedding of the unchanged complex (a
/// NODEARCPATCHSHIFT refused its preconditions: the node stays where the completed ones took it, part-way
/// along the arc): the strategy then treats that direction as locked.
/// How an arc collapse moves its node (CollapseOptions' node_merge, arc_merge, cheapest_fan).
struct ArcCollapseSteps {
    /// try node_merge (shift.hpp: the edge collapsed in the tet mesh, no refinement) before each
    /// NODEARCPATCHSHIFT; the shift runs where the merge refuses
    bool node_merge = true;
    bool arc_merge = true;     ///< with node_merge: shrink_arc first
    bool cheapest_fan = true;  ///< node_arc_patch_shift's fan order (shift.hpp)
};
[[nodiscard]] std::string embed_arc_collapse(TetMesh& m, Embedding& emb, HalfArc h, Arc last, ShiftStats& st,
                                             DirtyVerts& dirty, bool* untouched = nullptr,
                                             const ArcCollapseSteps& steps = {});

/// Pillow-patch collapse: the zipper of ARCPATCHSHIFTs of `moving` across p's faces until it lies on the
/// other arc. Pre: collapse::can_collapse_pillow_patch(cx, p, moving) is "".
/// `untouched` as for embed_arc_collapse (the zipper refused before its first shift). `merge`: shrink p
/// by edge collapses before the zipper (shrink_pillow_patch, shift.hpp).
[[nodiscard]] std::string embed_pillow_patch_collapse(TetMesh& m, Embedding& emb, Patch p, Arc moving, ShiftStats& st,
                                                      DirtyVerts& dirty, bool* untouched = nullptr, bool merge = true);

}  // namespace hexc::collapse
