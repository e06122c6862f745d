#pragma once
/// Shift operators on an embedded complex (paper Sec. 5.1-5.2, App. A.2), and de-refinement.
///
/// Base operators toggle exactly the elements Sec. 5.1 names and keep the embedding's counters exact, but
/// do not keep the embedding valid on their own (they are building blocks):
///
///   node_shift_base(n, e)    the node moves across edge e; if e was an arc edge it leaves its arc
///   arc_shift_base(a, f)     the edges of face f toggle in or out of arc a; f leaves its patch
///   patch_shift_base(p, c)   the faces of tet c toggle in or out of patch p; c moves to p's other block
///
///          before                 after patch_shift_base(p, c)         (cross-section: c has face F in p
///        b0    x                  b0    x                               and apex x)
///             / \                      /.\            F leaves p, the two other faces through x join it,
///            / c \                    /   \           and c moves from b0 to b1
///       ----F-----  p            ----.  c  .----  p
///        b1                       b1
///
/// Main operator that keeps the embedding valid on its own:
///
///   patch_shift(p, c)        on a non-boundary, non-feature patch p: refuses what it cannot do; when the
///                            toggle would put an element of c on two cells or fold p (c's apex on a
///                            node, arc or patch; for a c with 2 or 3 faces in p, an element leaving p
///                            that is not inside p only), first splits c 1:4 (rule IV of A.2) and shifts
///                            across the child on one of c's faces in p, whose apex is new and free.
///
///   arc_patch_shift(a, f)    ARCPATCHSHIFT (Alg. 1) for a face f with one edge e on arc a: the arc moves
///                            onto f's other two edges, and every patch around e is pulled along (see below);
///                            for f with two edges on a: the arc moves onto f's third edge and the patches
///                            at the skipped vertex are lifted off it through domes.
///
///   node_arc_patch_shift(n, e)  NODEARCPATCHSHIFT (Alg. 2) along the end edge e of one of n's arcs, for
///                            interior and boundary nodes (see below).
///
/// Every operator takes the mesh and the embedding; the embedding must be the mesh's listener (directly
/// or behind a CheckingListener) so refinement keeps it in sync. Refinement vertices are appended to a
/// caller-owned dirty list; derefine() later removes those no longer needed.
#include <array>
#include <cstdint>
#include <vector>

#include "complex/embedding.hpp"
#include "mesh/tet_mesh.hpp"

namespace hexc {

/// The refinement vertices awaiting de-refinement, each with the number of derefine() calls that could
/// not remove it. One that stays needed through kMaxDerefineTries calls is dropped: it has become part of
/// the cells' geometry, and retrying it forever would make every call cost the whole run's refinement
/// instead of the last operators'.
struct DirtyVerts {
    static constexpr std::uint8_t kMaxDerefineTries = 2;
    std::vector<Vert> verts;
    std::vector<std::uint8_t> fails;
    /// vertices that left `verts` still needed after kMaxDerefineTries calls: derefine_all tries them
    /// once more when the run is done
    std::vector<Vert> retired;
    void push_back(Vert v) {
        verts.push_back(v);
        fails.push_back(0);
    }
    [[nodiscard]] std::size_t size() const { return verts.size(); }
    [[nodiscard]] bool empty() const { return verts.empty(); }
};

/// Why node_merge refused after its preconditions held (ShiftStats::merge_refused): a kept curve or a
/// singular patch at the node, a boundary or feature face that would leave its plane, a cell pinched, a
/// sliver, the mesh collapse refused (link condition, inversion, the embedding's no-merge rules).
enum class NodeMergeRefusal : std::uint8_t { curve, not_flat, pinch, sliver, mesh };

/// What the operators did, for stats.
struct ShiftStats {
    std::uint64_t node_shifts = 0, arc_shifts = 0, patch_shifts = 0;  ///< base operator toggles
    std::uint64_t arc_patch_shifts = 0, node_arc_patch_shifts = 0;      ///< main operators completed
    std::uint64_t tet_splits = 0, face_splits = 0, edge_splits = 0;
    std::uint64_t collapses = 0;  ///< de-refinement edge collapses
    /// de-refinement: vertices tried, and retries left out (refused by their own star and tags last
    /// time, and no collapse touched them since)
    std::uint64_t derefine_tries = 0, derefine_skips = 0;
    std::uint64_t node_merges = 0;  ///< node_merge: nodes moved by an edge collapse instead of NODEARCPATCHSHIFT
    std::array<std::uint64_t, 5> merge_refused{};  ///< node_merge refusals by NodeMergeRefusal
    std::uint64_t patch_merges = 0;  ///< shrink_pillow_patch: vertices of a pillow patch merged away
    /// node merges whose merged vertex is an inner point of the edge (also in node_merges): both ends'
    /// stars would have inverted
    std::uint64_t merges_inside = 0;
    std::uint64_t arc_merges = 0;  ///< shrink_arc: inner vertices of a collapsing arc merged away
    /// Splits by the refinement rule of App. A.2 that asked for them (index 0..3 = rules I..IV); the dome
    /// of NODEARCPATCHSHIFT counts its spoke splits as I, face splits as II, tet splits as IV.
    std::array<std::uint64_t, 4> by_rule{};
};

enum class ShiftRefusal : std::uint8_t {
    none,
    bad_id,          ///< not a live cell or element
    not_incident,    ///< the element does not touch the cell the way the operator needs
    boundary_cell,   ///< a boundary patch cannot be shifted (surjectivity)
    fixed_cell,      ///< a feature cell stays where it is (Sec. 7.3, App. B)
    overlap,         ///< base operator: the shift would put an element into two cells
    refinement_failed,
    not_supported,   ///< a configuration the operator does not handle yet (named where it is refused)
};
[[nodiscard]] const char* to_string(ShiftRefusal r);

// ---- base operators (Sec. 5.1) ----------------------------------------------------------------------

/// Pre (checked): n live, e a live edge at node_vert(n). Post: the node is at e's other end; e is in no arc.
ShiftRefusal node_shift_base(const TetMesh& m, Embedding& emb, Node n, Edge e, ShiftStats& st);
/// Pre (checked): a live, the face of f has an edge of a, and none of its other edges is in another arc.
/// Post: each edge of the face is in a iff it was not; the face is in no patch.
ShiftRefusal arc_shift_base(const TetMesh& m, Embedding& emb, Arc a, HalfFace f, ShiftStats& st);
/// Pre (checked): p live and not on the boundary; c has a face in p; no face of c is in another patch.
/// Post: every face of c is in p iff it was not (seen from c's new block), c is in p's other block.
ShiftRefusal patch_shift_base(TetMesh& m, Embedding& emb, Patch p, Tet c, ShiftStats& st);

// ---- main operators (Sec. 5.2) ----------------------------------------------------------------------

struct PatchShiftResult {
    ShiftRefusal why = ShiftRefusal::none;
    Tet shifted;     ///< the tet that moved (c, or its child on F after a rule-IV split)
    bool refined = false;
    [[nodiscard]] bool ok() const { return why == ShiftRefusal::none; }
};
/// Shifts non-boundary, non-feature patch p across tet c (which has a face in p), splitting c 1:4 first
/// when the toggle alone would not keep the embedding valid (see shift_is_clean in shift.cpp). Post on success: a valid embedding stays valid. Cost O(1) (plus the split).
/// Whether toggling c's faces in p (k of them in p, all seen from one side) keeps the embedding valid
/// without refinement. What joins p's closure must be free; what leaves it must have been inside p only:
///   k = 1: the apex (the vertex off the face) joins: it must be free;
///   k = 2: the edge shared by the two faces not in p joins: free; the edge shared by the two faces in p
///          leaves: an interior edge of p (no arc, exactly those two patch faces);
///   k = 3: the vertex shared by the three faces leaves: no node, no arc, exactly those three patch faces
///          (so its three edges are interior to p too).
/// patch_shift refines (a 1:4 split of c) exactly when this is false. O(1).
[[nodiscard]] bool patch_shift_is_clean(const TetMesh& m, const Embedding& emb, Patch p, Tet c);
PatchShiftResult patch_shift(TetMesh& m, Embedding& emb, Patch p, Tet c, ShiftStats& st, DirtyVerts& dirty);

/// ARCPATCHSHIFT as a propeller sweep around the old arc edge e = (u, v) (cross-section view: e is a
/// point, faces around it are spokes, f the spoke towards its apex w):
///
///            P1   J              after: the arc is at w; P1 and P2 wrap around the tets between their
///          \  |  /               spoke and f (the tets change block), nearest first, so each later patch
///     P2 ---- e ----             sweeps inside the earlier ones; J, the last successor (A.1), takes f
///             |                  instead of sweeping; e ends up inside J; a patch that held f (q0) just
///             f -- w             loses it (its neighbours already reach u-w-v).
///
/// J is the spoke that balances the two sides (nearest the middle), except where cells are fixed: a
/// feature or boundary q0 needs J of the same kind, and no other patch around e may be fixed. A
/// boundary arc moves only across a boundary face, and its J is the boundary patch at the other end of
/// e's open ring. Refinement: rule III — f is split 1:3 when w is a node, on an arc, or on a patch other
/// than q0, or another arc has an edge of f (the arc moves across the sub-triangle on e); rule II — before each sweep, every spoke strictly
/// inside the swept run whose outer vertex is not free is split 1:3, and a run of one tet whose outer
/// edge lies on a patch or arc is split 1:4. Refusals (all before anything changes): bad_id,
/// not_incident (f has no edge of a; e has no patch but f's), fixed_cell
/// (a feature, singular or critical arc; a fixed patch that would have to sweep or take f),
/// boundary_cell (a boundary arc across an interior face), not_supported (f's three edges on a).
/// refinement_failed after a split was refused (exact orientation): the embedding is then left invalid.
///
/// Two arc edges (u, v), (v, w) in f (Alg. 1 with x = v; cross-section: the link of v, where the arc
/// pierces at U and W and every patch around it is a curve from U to W):
///
///            U                   after: the arc runs u-w; f leaves q0 (if any); every patch but J is
///          / | \                 lifted off v through its dome (the tets of its block at v between its
///        P1  f  P2 ... J          fan and f, f a wall of the dome: floor out, ceiling in, tets to the
///          \ | /                 other block), nearest f first per side of f around (u, v); J takes f
///            W                   and v ends inside J.
///
/// J, the sides and the fixed-cell and boundary rules are chosen around (u, v) as in the one-edge case.
/// Refinement: rule III — f is split 1:3 at c when (u, w) is on another arc or on a patch other than q0
/// (then the arc moves across (u, v, c) and (c, v, w)); the dome ceilings are refined as in
/// NODEARCPATCHSHIFT (spoke, face and tet splits, counted as rules I, II, IV). Refused as not_supported
/// before any change: v a node or on the arc twice, a patch twice around the arc at v.
struct ArcPatchShiftResult {
    ShiftRefusal why = ShiftRefusal::none;
    Vert apex;                  ///< the arc's new vertex: f's third vertex, or the rule-III split vertex
                                ///< (two arc edges: invalid, or the rule-III split vertex)
    Vert left;                  ///< two arc edges: the vertex that left the arc (f's middle vertex)
    const char* stage = nullptr;  ///< for refinement_failed: the step that could not be completed
    Patch successor;            ///< J, which took f (invalid when no patch took it)
    std::uint32_t swept = 0;    ///< patches lifted off e
    [[nodiscard]] bool ok() const { return why == ShiftRefusal::none; }
};
/// Pre (checked): see above. Post on success: a valid embedding stays valid; a has f's other two edges
/// instead of e (two arc edges: f's third edge instead of the other two). Cost O(sum over swept patches of the run
/// lengths · refinement; two edges: of the dome sizes). `node_apex`: NODEARCPATCHSHIFT
/// connects an arc to the moved node's vertex this way, so that vertex is accepted as f's apex (rule III
/// would otherwise route the arc around it); the caller then fixes the arc's end.
ArcPatchShiftResult arc_patch_shift(TetMesh& m, Embedding& emb, Arc a, HalfFace f, ShiftStats& st,
                                    DirtyVerts& dirty, Vert node_apex = {});

/// NODEARCPATCHSHIFT, as the paper's Alg. 2 without a last-successor arc (A.1 for boundary nodes: e must
/// be a boundary edge, boundary arcs move only through boundary patches, boundary patches are never
/// lifted and v ends inside one of them): NODESHIFT moves n from v to
/// w across e (e leaves its arc a0); then, until v is free, (1) every other arc of n reachable through a
/// patch p at e — walking p's fan at v from e to the arc's edge — is reconnected: rule I splits the fan's
/// inner spokes whose outer vertex is on a node or arc, ARCPATCHSHIFTs along the fan bring the arc to
/// w (the last one accepts the node's vertex as its apex), and e leaves the arc; (2) each patch still at v
/// is lifted off through a dome (the tets of one block at v between its faces there): floor out, ceiling
/// in, the dome's tets to the other block, after refining the dome's ceiling (split a spoke to a ceiling
/// vertex that is not free, 1:3 a face through v whose outer edge lies on a cell, 1:4 a tet whose
/// ceiling is a patch face). Refusals (before anything changes): bad_id, not_incident (e not the end edge of
/// one of n's arcs at v), boundary_cell (a boundary node along an interior edge), fixed_cell (n, another
/// arc of n, or a patch at v is a feature or critical cell; loops at n), not_supported (e on no arc; w
/// already a node — the arc collapse's last step, issue 5; a loop arc). refinement_failed afterwards leaves the embedding invalid (an arc of n not
/// reachable through a patch at e, a split refused in floating point).
struct NodeArcPatchShiftResult {
    ShiftRefusal why = ShiftRefusal::none;
    std::uint32_t arcs_reconnected = 0, domes = 0;
    const char* stage = nullptr;  ///< for refinement_failed: the step that could not be completed
    [[nodiscard]] bool ok() const { return why == ShiftRefusal::none; }
};
/// `last`: the last successor of App. A.1 — when n sits on a critical link (a domain crease, a feature or
/// singular curve) and e's arc a0 is on it, the link's other arc at n; it takes e (so it now ends at w
/// and passes through v) instead of being shifted, its patches stay at v, and fixed patches along it are
/// allowed. Invalid: none (every other arc of n is reconnected).
/// `cheapest_fan`: of the patch fans at e that reach an arc still to reconnect, take the one whose rule I/III
/// refinement is smallest (ties: the shortest fan, then wheel order); false: the first in the wheel of e (the order before
/// 2026-12-22, kept for comparisons in tests and benchmarks). Both are legal orders of Alg. 2.
NodeArcPatchShiftResult node_arc_patch_shift(TetMesh& m, Embedding& emb, Node n, Edge e, ShiftStats& st,
                                             DirtyVerts& dirty, Arc last = {}, bool cheapest_fan = true);

/// NODEMERGE (not in the paper; the arc collapse tries it before each NODEARCPATCHSHIFT): arc a0 loses
/// its end edge e = (v, w) at node n by a collapse of e in the tet mesh — v onto w (n moves to w), else
/// w onto v (n stays; w is a0's next vertex, or on a0's last edge the other node, which then comes to v)
/// — no shifts, no refinement. Only where that keeps the embedding valid on its own (the moving end is
/// `from`, the other `to`):
///   - a0 and every arc at `from` (and its node) on no kept curve (feature, singular, critical), no
///     singular patch at `from`, and every boundary and feature-surface face at `from` keeping `to` in
///     its plane (relative 1e-10): the domain and the features keep their shape;
///   - no pinch: every arc, patch and block whose image touches both v and w contains e;
///   - w is no node, or a0's other end node (`onto`: a0's last edge; the two nodes then share a vertex);
///   - the star of `from` moved onto `to` is no worse than a quarter of min(its shape now, de-refinement's
///     sliver floor), and the mesh collapse is allowed: link condition, no inverted tet (in space and in
///     its chart: collapse_edge's charts_positive), no two elements
///     of the complex merged (Embedding::allow_collapse under permit_node_merge).
/// Post on success: a0 lost e and n's arcs end at n's vertex (w or v); onto: the other node has the
/// surviving vertex and n none (the connectivity update merges them). Every refusal (fixed_cell,
/// overlap, not_supported, ...) changes nothing; st.merge_refused counts the reasons per direction tried.
/// Cost O(|star(v)| + |star(w)|).
ShiftRefusal node_merge(TetMesh& m, Embedding& emb, Node n, Edge e, ShiftStats& st);

/// ARCMERGE (not in the paper; the arc collapse runs it before its steps when node merges are on):
/// shortens arc a by edge collapses in the tet mesh, each inner vertex onto one of its two neighbours
/// along a, where node_merge's rules hold (as shrink_pillow_patch does for the moving arc). Why: every
/// edge left is one more step of the collapse, and a step whose merge is refused is a NODEARCPATCHSHIFT
/// that refines; arcs dragged by earlier shifts have many edges (a one-edge ARCPATCHSHIFT lengthens the
/// arc by one). Nodes never move. Post: the embedding is valid for the same complex, a's ends refreshed.
/// Returns the collapses (also in st.arc_merges). Cost O(|a| · star).
std::uint32_t shrink_arc(TetMesh& m, Embedding& emb, Arc a, ShiftStats& st);

/// PATCHMERGE (not in the paper; the pillow-patch collapse runs it before its zipper): shrinks pillow
/// patch p by edge collapses in the tet mesh — p's interior vertices onto a neighbour in p, the moving
/// arc's inner vertices onto a neighbour along it — each only where node_merge's rules hold (no kept
/// curve moves, boundary and feature faces stay in their planes, no pinch, no sliver, the embedding's
/// veto, no tet inverted in space or in its chart). Fewer faces of p: fewer zipper shifts, and no
/// refinement for the ones saved. Nodes and the stationary arc stay. Pre: the zipper's preconditions
/// (collapse_pillow_patch_embedding) hold. Post: the embedding is valid for the same complex; p is still a
/// disk bounded by the two arcs. Returns the collapses (also in st.patch_merges). Cost O(passes · |p| ·
/// star).
std::uint32_t shrink_pillow_patch(TetMesh& m, Embedding& emb, Patch p, Arc moving, ShiftStats& st);

// ---- de-refinement (A.2, last paragraph) ------------------------------------------------------------

/// Removes the vertices of `dirty` that refinement introduced and the embedding no longer needs, by edge
/// collapses the embedding allows (nodes never move; arc vertices only along their arc, patch vertices
/// only within their patch) that leave no sliver. Keeps the vertices it could not remove, up to
/// DirtyVerts::kMaxDerefineTries calls each (dead ids are dropped). Within a call, a vertex whose try
/// was refused by its own star and tags alone (no collapse tried) is not tried again until a collapse
/// touches its star; candidates the embedding's cell rules refuse (Embedding::move_rule) are not scored.
/// Both change no decision. Cost O(sum of the stars tried).
void derefine(TetMesh& m, DirtyVerts& dirty, ShiftStats& st);

/// One more de-refinement over a run's refinement vertices (`refined`: ids may repeat or have died; it is
/// sorted and deduplicated in place), newest first, repeated up to max_passes times while a pass removes
/// any: vertices that stayed needed through kMaxDerefineTries calls are often free once the run is done.
/// The passes share derefine's "not tried again until touched" state (nothing else runs in between).
void derefine_listed(TetMesh& m, std::vector<Vert>& refined, ShiftStats& st, int max_passes);

/// A run's cleanup: derefine_listed over every vertex of `dirty` and every one it retired, then `dirty`
/// is emptied. The collapse stage ends with it, and fuzz_shift before its growth check.
void derefine_all(TetMesh& m, DirtyVerts& dirty, ShiftStats& st, int max_passes);

}  // namespace hexc
