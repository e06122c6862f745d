#pragma once
/// Block bisection (paper Sec. 6.1.2, App. A Alg. 4): a quasi-pillow block — a zero block whose four
/// sides of zero area are empty (their patches collapsed) while the two others, ±t, hold more than two
/// patches between them (T-junctions) — is split in two by a new patch that extends a T-arc around it:
///
///        side +t:   X ══ line+ ══ Y       the T-arc s (an arc inside side +t along l, at a = a0) is
///                   ║             ║       extended along l to the block's rim on both ends, patch by
///        side -t:   X ══ line- ══ Y       patch (cut_patch at the T-node, collapse/bisect.hpp); from Y
///                                          the same line runs back to X through side -t.
///
/// The cycle A° = line+ ∪ line- (both in the plane a = a0 of the block's chart) splits the block's
/// boundary in two; a new patch bounded by A° splits the block: b keeps the patches with a <= a0 (and
/// the new patch on its +a side), a new block takes those with a >= a0. The new patch is a zero patch
/// (its sides along t have length 0): a pillow patch when both lines are single arcs, else a quasi-pillow
/// patch; the strategy collapses it next, and recursive bisection leaves pillow blocks (Fig. 14).
///
/// This extends one T-arc (the paper's Sec. 6.1.2) rather than every T-node first (Alg. 4's "for
/// simplicity" loop, which the reference follows): fewer cuts, the same end.
///
/// Executable (the paper's word): no zero arc on the block's patches (a zero arc could put the opposite
/// point of a cut on either of two nodes). Other refusals: not a quasi-pillow block, self-adjacent, the
/// cycle does not close.
///
/// Embedding (when a mesh is given): the new patch is the frontier between the tets b keeps (L) and the
/// rest, and must be a disk bounded by A° that meets the block's boundary nowhere else (Alg. 4 pulls the
/// boundary half a <= a0 off into the interior by PATCHSHIFTs). First the edges no such frontier can pass
/// are split: boundary edges joining two vertices of A° off it, interior edges joining a vertex of one
/// half to one of the other or to A°, and chords between two vertices of A°. Then, as the reference does
/// first, a discrete minimal surface: L is the source side of a minimum cut over b's tets (faces weighted
/// by parametric area; tets touching the left half tied to L, those touching the right half to the
/// rest; core/max_flow.hpp). The frontier is checked (every edge in two faces, A°'s in one, one fan per
/// vertex, Euler characteristic 1, one piece, both parts connected); where it is pinched at an edge or a
/// vertex, the free tets there are tied to one side and the cut is made again, and when ties cannot help
/// the interior edges from that element to the vertices that force its tets are split; where it has a
/// handle (Euler characteristic below 1, locally a disk), the free tets of one part along a short homology
/// loop of the surface (tree-cotree) are tied to the other part and the cut is made again, else the
/// spokes of the loops are split (≤ 12 refinements in all).
/// If no cut passes, the older methods follow after refining every interior edge between two boundary
/// vertices: the collar of the open boundary half (every tet touching it, enclosed pockets added,
/// checked the same way, then swept toward the cycle's plane by shelling steps), else the PATCHSHIFT
/// sweep: tets join L one at a time in order of their parametric coordinate along a, each only when its
/// contact with the rest's boundary is a disk of 1-3 faces (a shelling step), a stuck tet refined (1:4,
/// else an edge or face split; at most 64). When all fail the operator fails with the reasons: nothing of
/// the complex changed after the cuts, the embedding is valid (only refined). Measured on 24 generated kd
/// T-meshes (tests/test_bisect.cpp's embedded driver with 6 seeds, 2026-12-21): 66 block bisections, all
/// by the minimal cut (3 after tying off a handle), 1 failure (a genus-1 minimal surface that neither
/// ties, spoke splits, the collar nor the sweep repair), 23 models finish (without the handle cuts: 56,
/// 5 failures, 19).
#include <string>
#include <vector>

#include "complex/complex.hpp"
#include "complex/embedding.hpp"
#include "mesh/tet_mesh.hpp"
#include "shift/shift.hpp"

namespace hexc::collapse {

/// Returns "" when b is a quasi-pillow block whose bisection is executable, else why not (see above).
[[nodiscard]] std::string can_bisect_block(const Complex& cx, Block b);

/// What a block bisection created (ids in cx).
struct BlockBisectResult {
    Patch new_patch;                ///< bounded by A°, between b (side 0) and new_block (side 1)
    Block new_block;                ///< the part a >= a0
    std::vector<Patch> cut_patches;  ///< both halves of every patch the extension cut (for the work lists)
    std::uint32_t cuts = 0;          ///< patch cuts (Alg. 3 splits) made to close the cycle
    std::string surface;             ///< embedded: how the new patch was found (minimal cut, collar, sweep)
};

/// Bisects b: returns "" on success, or why not (then `out->cuts` tells whether patch cuts were already
/// made: each left a valid complex and embedding). m and emb are both given or both null (dry run).
/// Refinement splits are counted in st; their vertices are pushed to dirty.
[[nodiscard]] std::string bisect_block(Complex& cx, TetMesh* m, Embedding* emb, Block b, ShiftStats& st,
                                       DirtyVerts& dirty, BlockBisectResult* out = nullptr);

/// Block bisection along a 2-cycle of zero arcs that bounds no patch (paper Sec. 6.2: "a cycle of two
/// zero-arcs will be treated by means of a pillow-patch collapse (if it bounds a patch) or a block
/// bisection (otherwise), before one of these zero-arcs would be collapsed leaving a zero-loop-arc").
/// A° = {a1, a2}. The case the strategy meets (fuzz_collapse's dry runs: every such stop on seeds 1-4) is a
/// line block: zero extent along two axes, L > 0 along the third, a, and the two arcs cross it at a = a0,
/// 0 < a0 < L, each inside one of two adjacent sides. The cycle then splits b's boundary in two (the
/// patches with a <= a0 and those with a >= a0, each edge-connected across other arcs), and a new patch
/// bounded by A° splits b at a0 as Alg. 4 does: b keeps a <= a0 with the new patch on its +a side, a new
/// block takes the rest, both in b's chart. The new patch is a pillow patch of two zero arcs: the strategy
/// collapses it next (its arcs merge), then the remaining zero arc.
/// Refused (the reason returned, nothing changed): the arcs are not two live zero arcs between the same
/// two distinct nodes, a patch holds both (a pillow patch: collapse it instead), not both on b, b
/// self-adjacent or not a line block, the cycle at an end of b, the boundary not split in two parts on the
/// two sides of a0, an edge of b along a crossing a0 at another node or more than once (a zero arc along
/// a there: ambiguous), the arcs not on the sides the cut face borders.
/// Embedding (when a mesh is given): bisect_block's carving (the minimal cut, collar and sweep) with the
/// part a <= a0 as the left half; a failure there leaves everything unchanged (only refined).
[[nodiscard]] std::string can_bisect_block_at_cycle(const Complex& cx, Block b, Arc a1, Arc a2);
[[nodiscard]] std::string bisect_block_at_cycle(Complex& cx, TetMesh* m, Embedding* emb, Block b, Arc a1, Arc a2,
                                                ShiftStats& st, DirtyVerts& dirty, BlockBisectResult* out = nullptr);

}  // namespace hexc::collapse
