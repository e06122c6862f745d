#pragma once
/// The embedding updates of the collapse operators (paper Sec. 5.3): they change only the embedding
/// (inverse maps, anchors), never the Complex, and leave it valid for the complex AFTER the matching
/// connectivity update of Sec. 4.1 (engine/collapse):
///
///   collapse_arc_embedding(h)            arc a = h.arc() between n_from = from(h) and n_to = to(h):
///                                        n_from walks edge by edge along a onto n_to's vertex
///        n_from     n_to                 (NODEARCPATCHSHIFTs, the last one onto the node), dragging its
///          o=========o---                other arcs and the patches between them; afterwards no vertex
///         /            \                 holds n_from, no edge a, and every other arc of n_from ends at
///                                        n_to's vertex — the connectivity update re-targets those arc
///                                        ends to n_to and deletes a and n_from.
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
    std::uint32_t steps = 0;      ///< NODEARCPATCHSHIFTs (arc) or ARCPATCHSHIFTs (pillow patch) applied
    const char* stage = nullptr;  ///< for refinement_failed: the step that could not be completed
    [[nodiscard]] bool ok() const { return why == ShiftRefusal::none; }
};

/// Pre (checked, refusals before any change): h a live halfarc whose arc joins two distinct nodes (loops:
/// not_supported); n_from not feature, singular or critical (fixed_cell), not on the boundary unless the
/// arc is (A.1: boundary_cell); the per-step preconditions of node_arc_patch_shift (no fixed cell or loop
/// at n_from). Post on success: see above. refinement_failed (with `stage`) after a step could not be
/// completed leaves the embedding invalid. Cost O(arc length · NODEARCPATCHSHIFT).
CollapseEmbeddingResult collapse_arc_embedding(TetMesh& m, Embedding& emb, HalfArc h, ShiftStats& st,
                                               DirtyVerts& dirty);

/// Pre (checked, refusals before any change): p a live patch whose cycle is exactly two halfarcs of two
/// distinct arcs, `moving` one of them (not_incident otherwise); `moving` not feature, singular or critical,
/// and not boundary while the stationary arc is not (fixed_cell / boundary_cell, REFERENCE-NOTES 4.5);
/// `moving` on at least one patch besides p and every such patch movable (not_supported / fixed_cell).
/// Post on success: see above; p has no faces and `moving` no edges (their anchors invalid).
/// refinement_failed (with `stage`) leaves the embedding invalid. Cost O(|p|^2 + refinement).
CollapseEmbeddingResult collapse_pillow_patch_embedding(TetMesh& m, Embedding& emb, Patch p, Arc moving,
                                                        ShiftStats& st, DirtyVerts& dirty);

}  // namespace hexc
