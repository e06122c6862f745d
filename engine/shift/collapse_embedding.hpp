#pragma once
/// The embedding update of the pillow-patch collapse (paper Sec. 5.3): it changes only the embedding
/// (inverse maps, anchors), never the Complex, and leaves it valid for the complex AFTER the connectivity
/// update of Sec. 4.1 (collapse::collapse_pillow_patch_connectivity). The arc collapse's embedding update
/// is collapse::embed_arc_collapse (NODEARCPATCHSHIFTs edge by edge).
///
///   collapse_pillow_patch_embedding(p, moving)   p's cycle is two halfarcs, `moving` and the stationary
///                                        arc s, between the same two nodes: the zipper moves `moving`
///        N1 ---- s ---- N2               across p's faces (ARCPATCHSHIFTs over one or two arc edges)
///           \__ moving _/                until p has none; edges that land on s stay s's, so `moving`
///                                        ends with no edges and every other patch at it is attached
///                                        along s — the connectivity update replaces `moving` by s in
///                                        every cycle and deletes p and `moving`.
#include <cstdint>

#include "shift/shift.hpp"

namespace hexc {

struct CollapseEmbeddingResult {
    ShiftRefusal why = ShiftRefusal::none;
    std::uint32_t steps = 0;      ///< ARCPATCHSHIFTs applied
    const char* stage = nullptr;  ///< why it was refused, or for refinement_failed the step that failed
    [[nodiscard]] bool ok() const { return why == ShiftRefusal::none; }
};

/// Pre (checked, refusals before any change): p a live patch whose cycle is exactly two halfarcs of two
/// distinct arcs, `moving` one of them (not_incident otherwise); `moving` not feature, singular or critical,
/// and not boundary while the stationary arc is not (fixed_cell / boundary_cell, REFERENCE-NOTES 4.5);
/// `moving` on at least one patch besides p and every such patch movable (not_supported / fixed_cell).
/// Post on success: see above; p has no faces and `moving` no edges (their anchors invalid).
/// refinement_failed (with `stage`) leaves the embedding invalid. Cost O(|p|^2 + refinement).
/// `shrink`: after the preconditions, shrink p by edge collapses first (shrink_pillow_patch, shift.hpp).
CollapseEmbeddingResult collapse_pillow_patch_embedding(TetMesh& m, Embedding& emb, Patch p, Arc moving,
                                                        ShiftStats& st, DirtyVerts& dirty, bool shrink = false);

}  // namespace hexc
