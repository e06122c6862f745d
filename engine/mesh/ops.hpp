#pragma once
/// Local operations on a TetMesh: a predicate, a committing function and a result naming every new id.
///
/// Each committing function gathers (reads only), decides (all checks), then commits (writes only): a
/// refused operation returns a result with `why != Refusal::none` and leaves the mesh bit-identical, so
/// no rollback exists. Cost is O(local star); after reserve() nothing allocates in steady state, and
/// nothing scans the mesh. Parametric coordinates of a new vertex are interpolated linearly in the chart
/// of every tet that contains it. The full record of a commit is TetMesh::last_delta(), which the
/// listener (if any) receives before the function returns.
#include <array>
#include <span>

#include <Eigen/Core>

#include "mesh/tet_mesh.hpp"

namespace hexc {

enum class Refusal : std::uint8_t {
    none,
    dead_element,          ///< the id is not a live element (or `from` is not on the edge)
    bad_parameter,         ///< barycentric coordinates not strictly inside, not summing to 1, or non-finite
    degenerate_result,     ///< a new tet would have zero or negative volume (exact orientation test)
    boundary_vertex,       ///< a boundary vertex may only collapse along a boundary edge
    link_condition,        ///< the collapse would glue non-adjacent parts (lk(a) ∩ lk(b) != lk(ab))
    vetoed,                ///< the listener (e.g. the embedding) forbade it
    not_flippable,         ///< a flip's configuration is absent (boundary face/edge, ring size, existing edge or face)
    chart_mismatch,        ///< a flip's tets do not share one chart
    chart_inverted,        ///< a collapse asked to keep the charts positive would invert a tet there
};
[[nodiscard]] const char* to_string(Refusal r);

/// 1:4 split of t at the point with barycentric coordinates `bary` (w.r.t. corners 0..3).
/// tets[i] is t with corner i replaced by v; tets[0] keeps t's id. Child i's face i is t's old face i.
struct SplitTetResult {
    Refusal why = Refusal::none;
    Vert v;
    std::array<Tet, 4> tets;
    [[nodiscard]] bool ok() const { return why == Refusal::none; }
};
/// Pre: none (checked). Post on success: V+1, E+4, F+6, T+3. Cost O(1).
[[nodiscard]] Refusal can_split_tet(const TetMesh& m, Tet t, const Eigen::Vector4d& bary);
[[nodiscard]] SplitTetResult split_tet(TetMesh& m, Tet t, const Eigen::Vector4d& bary);

/// 1:3 split of the face of h at barycentric `bary` w.r.t. hf_verts(h); both incident tets split 1:3.
/// tets[3s + j]: the child on side s (0 = tet_of(h), 1 = the opposite tet) in which face vertex j was
/// replaced by v; tets[0] and tets[3] keep the parents' ids.
struct SplitFaceResult {
    Refusal why = Refusal::none;
    Vert v;
    std::array<Tet, 6> tets;
    int n_tets = 0;  ///< 3 on the boundary, 6 inside
    [[nodiscard]] bool ok() const { return why == Refusal::none; }
};
/// Post on success (interior face): V+1, E+5, F+8, T+4; (boundary face): V+1, E+4, F+5, T+2. Cost O(1).
[[nodiscard]] Refusal can_split_face(const TetMesh& m, HalfFace h, const Eigen::Vector3d& bary);
[[nodiscard]] SplitFaceResult split_face(TetMesh& m, HalfFace h, const Eigen::Vector3d& bary);

/// Split of edge e = (a, b) (a = edge_v(e,0)) at (1-s) a + s b, 0 < s < 1: each of the k ring tets
/// becomes two. e keeps its id as (a, v); `upper` is the new edge (v, b). new_tets[i] is the child of
/// ring tet i containing b (the child containing a keeps the ring tet's id).
struct SplitEdgeResult {
    Refusal why = Refusal::none;
    Vert v;
    Edge upper;
    std::span<const Tet> new_tets;  ///< valid until the next operation
    [[nodiscard]] bool ok() const { return why == Refusal::none; }
};
/// Post on success, k ring tets: interior edge V+1, E+1+k, F+2k, T+k; boundary edge V+1, E+2+k,
/// F+2k+1, T+k. Cost O(k).
[[nodiscard]] Refusal can_split_edge(const TetMesh& m, Edge e, double s);
[[nodiscard]] SplitEdgeResult split_edge(TetMesh& m, Edge e, double s);

/// Collapse of edge e: vertex `from` moves onto the other end `to` and is freed, with the k ring tets.
/// Refused unless: the link condition holds (with the boundary treated as a cone to a ghost vertex);
/// a boundary `from` moves only along a boundary edge; every tet that moves stays strictly positive
/// (exact test); the listener does not veto. The moved corners take `to`'s parametric coordinates,
/// transported into each tet's chart across faces (rigid fit where neighbouring charts differ).
struct CollapseEdgeResult {
    Refusal why = Refusal::none;
    Vert to;
    [[nodiscard]] bool ok() const { return why == Refusal::none; }
};
/// Post on success (interior edge, k ring tets): V-1, E-(k+1), F-2k, T-k. Cost O(|star(from)| + |star(to)|).
[[nodiscard]] Refusal can_collapse_edge(const TetMesh& m, Edge e, Vert from);
/// `charts_positive`: also refuse (chart_inverted) when a moved tet would not be strictly positive in
/// its chart with `to`'s transported coordinates (exact test) — node merges move a vertex a whole arc
/// edge in the parametrization, de-refinement only back over its own refinement.
[[nodiscard]] CollapseEdgeResult collapse_edge(TetMesh& m, Edge e, Vert from, bool charts_positive = false);

/// Whether two chart coordinates of one vertex (in two tets) are the same point of one chart up to
/// rounding: |a - b|_inf <= 1e-9 (1 + |a|_inf). The flips and engine/remesh act only on tets that agree so.
[[nodiscard]] inline bool same_chart_point(const Vec3& a, const Vec3& b) {
    return (a - b).lpNorm<Eigen::Infinity>() <= 1e-9 * (1.0 + a.lpNorm<Eigen::Infinity>());
}

/// Face swap (2-3 flip) of the interior face of h = (a, b, c) between t0 = tet_of(h) = (a, b, c, d) and
/// t1 = tet_of(opp(h)) = (b, a, c, e): the two tets become (a, b, d, e), (b, c, d, e), (c, a, d, e) around
/// the new edge (d, e). Refused unless: the face is interior; d and e are not yet joined by an edge; the
/// two tets agree on the chart coordinates of a, b, c (one chart up to rounding, same_chart_point; the
/// new tets take t0's coordinates and e's from t1); every new tet is strictly positive in XYZ and in the chart (exact tests); the listener does not
/// veto (allow_flip). tets[0], tets[1] keep t0's and t1's ids.
struct FlipResult {
    Refusal why = Refusal::none;
    std::array<Tet, 3> tets;
    int n_tets = 0;  ///< 3 after a 2-3 flip, 2 after a 3-2 flip
    Edge edge;       ///< 2-3: the new edge (d, e); 3-2: NONE
    [[nodiscard]] bool ok() const { return why == Refusal::none; }
};
/// Post on success: V+0, E+1, F+2, T+1. Cost O(valence of d).
[[nodiscard]] Refusal can_flip_23(const TetMesh& m, HalfFace h);
[[nodiscard]] FlipResult flip_23(TetMesh& m, HalfFace h);

/// Edge removal (3-2 flip) of the interior edge e = (a, b) with exactly three ring tets around it, ring
/// vertices c0, c1, c2: the three tets become (c0, c1, c2, a) and (c0, c1, c2, b) (reordered positive),
/// e and one tet are freed. Refused unless: e is interior with ring size 3; no face (c0, c1, c2) exists
/// yet; the ring tets agree on the chart coordinates of every shared vertex (same_chart_point); both new tets are strictly
/// positive in XYZ and in the chart (exact tests); the listener does not veto. tets[0], tets[1] reuse the
/// first two ring tets' ids.
/// Post on success: V+0, E-1, F-2, T-1. Cost O(valence of c0).
[[nodiscard]] Refusal can_flip_32(const TetMesh& m, Edge e);
[[nodiscard]] FlipResult flip_32(TetMesh& m, Edge e);

/// De-refinement of one vertex: collapse v along the first of its edges (in star order, so
/// deterministic) whose collapse is allowed. Refused (with the last reason) when none is.
/// Cost O(sum over tried edges of the two stars).
[[nodiscard]] CollapseEdgeResult remove_vertex(TetMesh& m, Vert v);

}  // namespace hexc
