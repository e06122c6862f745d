#pragma once
/// Background-mesh remeshing that keeps the embedding (paper App. A.3, issue 10).
///
/// After collapsing, the tet mesh carries the refinement of tracing and of the shift operators: tets with
/// tiny angles, which make the blockwise maps badly conditioned. remesh() improves the worst tets greedily:
/// a priority queue holds tets below the target minimum dihedral angle, worst first, keyed (quality, id,
/// generation); each popped tet (at most max_tries times) gets the first operation that raises the
/// minimum dihedral angle over the tets it touches by a real margin (2% of it, at most 0.1°) without
/// making a face angle smaller than the smallest it replaces (below the target):
///   1. vertex relocation of one of its corners, steepest first: the neighbour average, then a few
///      steps of gradient ascent on the star's worst dihedral angle with backtracking, each point snapped
///      into the vertex's cell: an interior vertex anywhere inside its old star, a patch vertex onto its
///      old patch fan (the patch's iso-coordinate in the chart kept), an arc vertex along its two old arc
///      edges; nodes never move, and a corner whose star holds a worse tet than the popped one is skipped
///      (that tet was worked on before and stayed). On the boundary, a patch vertex moves only where its
///      fan is planar and an arc vertex only where its arc is straight, so the domain keeps its shape;
///   2. face swap (flip_23) and edge removal (flip_32), vetoed by the embedding unless the cavity lies in
///      one block (Embedding::allow_flip);
///   3. edge collapse of one of its short edges (collapse_edge, vetoed by the embedding unless it stays
///      inside one cell's closure);
///   4. split-then-relocate of one of its two longest edges: the new vertex is placed by the same ascent,
///      inside the edge's cell (along the edge on an arc or the boundary), planned on the children before
///      anything is committed; a split must raise the worst angle by a quarter (it adds tets).
/// Every operation keeps every tet strictly positive in XYZ and in its chart (exact orient3d). Charts: an
/// operation runs only where all tets it touches agree on the chart coordinates of every shared vertex
/// (one chart up to rounding, mesh/ops.hpp same_chart_point), so new coordinates are interpolated in that
/// chart and no transition has to be applied; near a cut or a singularity the mesh is left as it is.
/// Cost O(local) per operation (candidates are evaluated worst tet first with an early out, in cosines,
/// the fixed face of each moving tet computed once; a relocation or split that failed is not planned
/// again until a tet around it changes); deterministic.
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "complex/embedding.hpp"
#include "mesh/tet_mesh.hpp"

namespace hexc::remesh {

struct Quality {
    double min_dihedral = 180, avg_dihedral = 0;  ///< degrees, over every dihedral angle of every tet
    double min_face_angle = 180;                  ///< degrees, over every face angle
    std::uint32_t tets = 0;
};

/// Quality of the whole mesh. O(mesh).
[[nodiscard]] Quality measure(const TetMesh& m);

/// Smallest dihedral angle of the tet (a, b, c, d), in degrees (0 for a flat tet).
[[nodiscard]] double min_dihedral(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

struct RemeshOptions {
    /// Tets whose smallest dihedral angle is below this (degrees) are worked on; remeshing stops when none
    /// is left or none can be improved. The 5°: the time grows with the target more than the worst
    /// angle does (release, on main with patch merges: s15c_cylinder 5° 0.049 s, 1738 tets worked on,
    /// worst 0.073° -> 0.188°; 10° 0.088 s, the same worst; s07c_notch 5° 0.0046 s -> 2.50°, 10° 0.011 s
    /// -> 2.48°; README, Remeshing).
    double target_min_dihedral = 5;
    /// Budget of committed operations (0: 4 per tet of the input) and of wall time (0: none). The time
    /// budget makes the result depend on the machine; the operation budget does not.
    std::uint64_t max_ops = 0;
    double max_seconds = 0;
    bool relocate = true, flip = true, collapse = true, split = true;
    /// How often one tet (slot and generation) is worked on: a tet that no operation improved is retried
    /// only when its neighbourhood changed, and at most this often in all.
    std::uint32_t max_tries = 2;
    /// Gradient steps of one relocation (each with backtracking) after the neighbour average. Two: more
    /// steps push one vertex far for a small gain and cost the time (release, on main with patch merges,
    /// s15c_cylinder 0.057 s at 4 against the collapse's 0.053 s, 0.050 s at 2, the same worst angle).
    int ascent_steps = 2;
    /// No operation makes a face angle smaller than the smallest one it replaces, unless it stays at or
    /// above the target: the minimum face angle never drops below min(its old value, the target).
    bool keep_face_angle = true;
    /// Called after every committed operation with its name (fuzz driver and tests run the checkers).
    std::function<void(const char*)> after_op;
};

struct RemeshStats {
    Quality before, after;
    std::uint64_t relocations = 0, flips_23 = 0, flips_32 = 0, collapses = 0, splits = 0;
    std::uint64_t split_moves = 0;  ///< relocations (counted there too) of a split's new vertex off the midpoint
    std::uint64_t pops = 0;  ///< tets worked on (popped, alive, current, within max_tries)
    std::uint64_t chart_refusals = 0;  ///< candidate operations skipped because their tets' charts differ
    bool budget_hit = false;
    double seconds = 0;
    [[nodiscard]] std::uint64_t ops() const { return relocations + flips_23 + flips_32 + collapses + splits; }
};

// ---- moving a vertex inside its cell (shared with the node merge at an inner point, engine/shift) -----

/// Whether the tets agree on the chart coordinates of every vertex they share (same_chart_point): one
/// chart up to rounding, so a moved vertex's new coordinates can be interpolated in it.
[[nodiscard]] bool one_chart(const TetMesh& m, const std::vector<Tet>& tets);

/// The chart coordinates at parameter s of the segment from chart point ua to ub (an arc edge: an iso-line
/// of the chart), the coordinates the two ends share kept exactly, so the point stays on the iso-line.
[[nodiscard]] Vec3 chart_on_segment(const Vec3& ua, const Vec3& ub, double s);

/// The chart coordinates w at p of the tet with corners x and chart coordinates u, by the tet's affine
/// chart map (p's barycentric coordinates in x applied to u), when p lies in the closed tet x; false when
/// it does not, or x is flat in doubles.
[[nodiscard]] bool chart_point_in(const std::array<Vec3, 4>& x, const std::array<Vec3, 4>& u, const Vec3& p, Vec3& w);

/// Moves vertex v to p with chart coordinates w in every tet of `star` (v's star). Pre: the tets of the
/// star stay positive in space and in their chart there (the caller checked it exactly). O(|star|).
void place_vertex(TetMesh& m, const std::vector<Tet>& star, Vert v, const Vec3& p, const Vec3& w);

/// Remeshes m in place. Pre: m is valid, emb is the embedding of a complex in m and receives m's changes
/// (m.listener is emb, or a listener forwarding to it). Post: m valid, emb valid if it was, no tet
/// inverted in XYZ or in its chart; the complex is unchanged.
RemeshStats remesh(TetMesh& m, const Embedding& emb, const RemeshOptions& opt = {});

}  // namespace hexc::remesh
