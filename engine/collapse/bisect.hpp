#pragma once
/// Patch bisection (paper Sec. 6.1.1, App. A Alg. 3): a quasi-pillow patch — a zero patch whose two
/// sides of zero length are empty (their arcs collapsed) while the two others hold more than two arcs
/// between them (T-junctions) — is split in two by a new zero arc that extends the T-junction nearest to
/// one end of the patch across it:
///
///        N1 ─────── b1 ─────── Y ── b_last ── N0         side k+2 (runs back to N0)
///                              ┆ c (new, length 0)
///        N1 ─── ... ─── X ─── a_first ─────── N0         side k   (runs away from N0)
///
/// a_first and b_last are the first arcs of the two sides at the common corner node N0 (sides k+1 and
/// k+3 are empty, so both sides start at N0 parametrically). When their lengths differ, the longer one
/// is split at a new node so that its piece at N0 is as long as the shorter arc (the quantization stays
/// valid: the pieces are l_down and l_up - l_down). The new arc c joins the far ends X, Y of the two
/// equal first arcs; patch p keeps everything beyond c, a new patch q takes {a_first, c, b_last} — a
/// patch whose arc c the strategy collapses next, leaving a pillow patch.
///
/// Executable (the paper's word) means the choice is unambiguous: no zero arc on sides k and k+2 (where
/// a zero arc could put the opposite point on either of two nodes). Other refusals: p not a quasi-pillow
/// patch, an arc twice on p's cycle (self-adjacent), a loop arc involved, c would be a loop.
///
/// Connectivity: every patch cycle and block frame that held the split arc holds both pieces (side
/// begins kept on the same arcs; edge runs, side arcs, edge_nodes, side_nodes updated), c and q are
/// added to the frames of p's blocks (q on the side p is on, c a side arc there). check_tmesh with
/// TMeshCheckOptions{.degenerate, .require_quantization} holds after it when it held before.
///
/// Embedding (when a mesh is given): the new node goes to the interior vertex of the split arc's path
/// nearest to the fraction l_down / l_up of its parametric length — a single-edge arc has its edge
/// split first; c is the shortest path (parametric) from X's to Y's vertex over edges of p that touch p's
/// boundary only at those two vertices; where none exists, p is refined (edges of p joining two vertices
/// of its boundary that are not arc edges are split at their midpoint, faces of p whose three edges are
/// arc edges are split 1:3) and the search repeats. q takes the faces of p on a_first's side of c (a
/// flood across edges of no arc). check_embedding holds after it when it held before.
#include <array>
#include <cstdint>
#include <string>

#include "complex/complex.hpp"
#include "complex/embedding.hpp"
#include "mesh/tet_mesh.hpp"
#include "shift/shift.hpp"

namespace hexc::collapse {

/// The choice Alg. 3 makes for a quasi-pillow patch (plan_patch_bisection).
struct PatchBisection {
    Patch p;
    int side = -1;  ///< k: the side whose first arc is a_first (side k+2 holds b_last)
    HalfArc first;  ///< a_first: the halfarc of side k leaving N0 (cycle order)
    HalfArc last;   ///< b_last: the halfarc of side k+2 arriving at N0
    /// 0: the first arcs have equal length (c joins their far ends); 1: `first` is split; 2: `last` is.
    int split = 0;
    std::int32_t near_length = 0;  ///< length of the split arc's piece at N0 (= the shorter arc's)
};

/// Returns "" when p is a quasi-pillow patch whose bisection is executable, else why not (see above).
[[nodiscard]] std::string can_bisect_patch(const Complex& cx, Patch p);
/// The choice of Alg. 3. Pre: can_bisect_patch(cx, p) is "".
[[nodiscard]] PatchBisection plan_patch_bisection(const Complex& cx, Patch p);

/// A cut of patch p by a new arc c parallel to side k+3, at quantized distance d from it: the points X
/// on side k and Y on side k+2 at distance d from side k+3 (measured along side k from its start N0 and
/// along side k+2 back from its end N3) become the ends of c; an arc of side k or k+2 with such a point
/// inside is split there. c gets the length of side k+3 (0 when side k+3 is empty, the quasi-pillow case).
/// This is Alg. 3's split for any patch: the quasi-pillow bisection is the cut at the nearest T-junction,
/// the block bisection (collapse/block_bisect.hpp) extends a T-junction across patches with it.
struct PatchCut {
    Patch p;
    int side = -1;          ///< k
    std::int32_t d = 0;     ///< distance of c from side k+3
    /// Per end (0: X on side k, 1: Y on side k+2): the halfarc of that side holding the point inside
    /// (split) or ending at it (not split; then `node` is the point).
    std::array<HalfArc, 2> at;
    std::array<bool, 2> split{};
    std::array<std::int32_t, 2> first_length{};  ///< when split: length of the piece from arc_node[a][0]
    std::array<Node, 2> node;
};

/// Returns "" when the cut of p at side k, distance d is executable: p live with no arc twice, no loop
/// arc, no zero arc on sides k and k+2 (the point could be either of two nodes), every length set,
/// 0 < d < length of side k, and c would not be a loop (X != Y).
[[nodiscard]] std::string can_cut_patch(const Complex& cx, Patch p, int k, std::int32_t d);
/// Pre: can_cut_patch(cx, p, k, d) is "".
[[nodiscard]] PatchCut plan_patch_cut(const Complex& cx, Patch p, int k, std::int32_t d);

/// What a bisection created (ids in cx).
struct BisectResult {
    Node new_node;  ///< the split node X or Y (invalid when nothing was split); cut_patch: X's split
    /// the split arc's part from the new node to its old node 1 (the old id keeps the part from node 0)
    Arc split_piece;
    Arc new_arc;      ///< c
    Patch new_patch;  ///< q: the part at corner N0 ({a_first, c, b_last} for a quasi-pillow patch)
    Node new_node_y;  ///< cut_patch: Y's split node (invalid when Y was a node)
    Arc split_piece_y;
};

/// Bisects p per Alg. 3: returns "" on success, or why it is not executable (then nothing changed).
/// m and emb are both given (emb embeds cx in m and is its listener) or both null (dry run: the complex
/// only). Refinement splits are counted in st; their vertices are pushed to dirty (derefine is the
/// caller's). `out` (optional) names the new cells. A failure after the checks (a refused mesh split, no
/// interior path after refinement) is reported with "failed" in the reason; the complex is then
/// unchanged and the embedding valid, possibly refined.
[[nodiscard]] std::string bisect_patch(Complex& cx, TetMesh* m, Embedding* emb, Patch p, ShiftStats& st,
                                       DirtyVerts& dirty, BisectResult* out = nullptr);

/// The cut of PatchCut, embedded like bisect_patch (same contract; `out`'s y fields name Y's split).
[[nodiscard]] std::string cut_patch(Complex& cx, TetMesh* m, Embedding* emb, Patch p, int k, std::int32_t d,
                                    ShiftStats& st, DirtyVerts& dirty, BisectResult* out = nullptr);

// ---- the connectivity pieces (exposed for tests and for the block bisection) ----------------------

/// Splits arc a at a new node: a keeps (arc_node[a][0], new node) with length `first_length`, the new
/// arc (new node, arc_node[a][1]) gets the rest of a's length (and of its parametric length, in
/// proportion `param_fraction`) and a's flags; the node gets a's boundary flag. Every patch cycle and
/// block frame holding a holds both pieces in order. Pre: a live, not a loop, 0 <= first_length <=
/// arc_length[a], the quantization set. Returns the new node and the new arc.
struct ArcSplit {
    Node node;
    Arc piece;
};
ArcSplit split_arc_connectivity(Complex& cx, Arc a, std::int32_t first_length, double param_fraction);

}  // namespace hexc::collapse
