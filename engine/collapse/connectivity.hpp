#pragma once
/// Connectivity updates of the collapses (paper Sec. 4.1) on the T-mesh, with its frames kept.
///
/// A collapse of cell s between s1 and s2 (s1 vanishes): every cell bounded by s1 is bounded by s2
/// instead, then s and s1 are deleted. Here the three cases the collapsing strategy needs:
///
///   arc collapse          n_from -- a --> n_to        every arc end at n_from moves to n_to
///   pillow-patch collapse  a_moving  ==p==  a_stat     every patch cycle with a_moving takes a_stat
///   pillow-block collapse  p_vanish  ==b==  p_stay     the block beyond p_vanish takes p_stay
///
/// Deleted cells become tombstones (flag_dead) so ids stay stable while work lists hold them;
/// compact_complex renumbers at the end. The T-mesh frames (patch sides, block corners, edge runs,
/// side lists) are updated in O(size of the cells around the collapse), so check_tmesh with
/// TMeshCheckOptions::degenerate holds after every call; the quantization is untouched (collapsed cells
/// have length, area or volume 0, so every sum is preserved).
///
/// The embedding is not touched here: engine/shift's embedded collapses move it first, so that it is
/// valid for the complex these functions leave.
#include <string>
#include <vector>

#include "complex/complex.hpp"
#include "complex/embedding.hpp"
#include "mesh/tet_mesh.hpp"

namespace hexc::collapse {

/// Returns "" when arc h.arc() may be collapsed with halfarc h's from-node vanishing, else why not:
/// the arc must be live with two distinct live nodes, and no other arc may join the same two nodes
/// (it would become a loop: the strategy handles such 2-cycles by patch collapse or block bisection).
[[nodiscard]] std::string can_collapse_arc(const Complex& cx, HalfArc h);
/// Pre: can_collapse_arc(cx, h) is "". Post: every arc end at n_from = halfarc_from(h) is at
/// n_to = halfarc_to(h); the arc is gone from every patch cycle (its side shrinks, possibly to empty)
/// and every block frame; n_from is replaced by n_to in every frame; the arc and n_from are dead.
void collapse_arc_connectivity(Complex& cx, HalfArc h);

/// Returns "" when p is a pillow patch that may collapse with `moving` vanishing: p live, its cycle two
/// halfarcs on two distinct arcs joining the same two nodes, `moving` one of them.
[[nodiscard]] std::string can_collapse_pillow_patch(const Complex& cx, Patch p, Arc moving);
/// The other arc of pillow patch p. Pre: p's cycle has two halfarcs.
[[nodiscard]] Arc pillow_partner(const Complex& cx, Patch p, Arc moving);
/// Pre: can_collapse_pillow_patch is "". Post: every patch cycle and block frame that held `moving`
/// holds the stationary arc instead (same ends, so the same direction); p and `moving` are dead.
void collapse_pillow_patch_connectivity(Complex& cx, Patch p, Arc moving);

/// Returns "" when b is a pillow block that may collapse with patch `vanishing` deleted: b live with
/// exactly two halfpatches, on two distinct patches with the same arc set, `vanishing` one of them and
/// not on the boundary (the block beyond it takes the other patch).
[[nodiscard]] std::string can_collapse_pillow_block(const Complex& cx, Block b, Patch vanishing);
/// The other patch of pillow block b.
[[nodiscard]] Patch pillow_block_partner(const Complex& cx, Block b, Patch vanishing);
/// Pre: can_collapse_pillow_block is "". Post: the other patch faces the block b1 beyond `vanishing`
/// where it faced b (side directions and the transition rotation re-expressed through `vanishing`'s
/// transition), b1's frame lists it where it listed `vanishing`; b and `vanishing` are dead.
void collapse_pillow_block_connectivity(Complex& cx, Block b, Patch vanishing);

/// Returns "" when b is a cigar block (paper Sec. 4, Fig. 7e; REFERENCE-NOTES 4.6) that may collapse: b
/// live, bounded by a single halfpatch of a patch whose other side is another block (not the boundary).
[[nodiscard]] std::string can_collapse_cigar_block(const Complex& cx, Block b);
/// What a cigar collapse deletes besides b and its patch: the arcs left on no patch and the nodes left on
/// no arc (Sec. 4.1: isolated cells are deleted). Pre: can_collapse_cigar_block is "".
struct CigarLeftovers {
    std::vector<Arc> arcs;
    std::vector<Node> nodes;
};
[[nodiscard]] CigarLeftovers cigar_leftovers(const Complex& cx, Block b);
/// Pre: can_collapse_cigar_block is "". Post: b, its patch and the leftovers are dead; the block beyond
/// no longer lists the patch (its side lists lose the patch and arcs that left it).
void collapse_cigar_block_connectivity(Complex& cx, Block b);

/// Renumbers the live cells densely (in id order) and drops the dead ones, in the complex and in the
/// embedding's tags and anchors (when emb is given: then m is its mesh). Returns the old-to-new maps (NONE
/// for dead cells). O(complex + mesh).
struct CellMaps {
    std::vector<std::uint32_t> node, arc, patch, block;
};
CellMaps compact_complex(Complex& cx, Embedding* emb, const TetMesh* m);

}  // namespace hexc::collapse
