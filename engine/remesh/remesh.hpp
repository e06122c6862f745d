#pragma once
/// Background-mesh remeshing that keeps the embedding (paper App. A.3, issue 10).
///
/// After collapsing, the tet mesh carries the refinement of tracing and of the shift operators: tets with
/// tiny angles, which make the blockwise maps badly conditioned. remesh() improves the worst tets greedily:
/// a priority queue holds tets below the target minimum dihedral angle, worst first, keyed (quality, id,
/// generation); each popped tet gets the first operation that raises the minimum dihedral angle over the
/// tets it touches (strictly):
///   1. vertex relocation of one of its corners: an interior vertex anywhere inside its star, a patch
///      vertex on its patch (onto a point of its old patch fan, so the patch's iso-coordinate in the chart
///      is kept), an arc vertex along one of its two arc edges; nodes never move. On the boundary, a patch
///      vertex moves only where its fan is planar and an arc vertex only where its arc is straight, so the
///      domain keeps its shape;
///   2. face swap (flip_23) and edge removal (flip_32), vetoed by the embedding unless the cavity lies in
///      one block (Embedding::allow_flip);
///   3. edge collapse (collapse_edge, vetoed by the embedding unless it stays inside one cell's closure);
///   4. edge split of the tet's longest edge at its midpoint.
/// Every operation keeps every tet strictly positive in XYZ and in its chart (exact orient3d). Charts: an
/// operation runs only where all tets it touches agree on the chart coordinates of every shared vertex
/// (one chart up to rounding, mesh/ops.hpp same_chart_point), so new coordinates are interpolated in that
/// chart and no transition has to be applied; near a cut or a singularity the mesh is left as it is. Cost O(local) per operation; deterministic.
#include <cstdint>
#include <functional>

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
    /// is left or none can be improved. 10° rather than the 5°: the tets between 5° and 10° are
    /// improved too (they are most of the tets a collapse's refinement leaves behind; s07c_notch: 1192
    /// relocations instead of 286) for 3.8x the time (0.37 s instead of 0.10 s there), while the worst,
    /// locked tets end the same (0.82°). 20° costs 9x more again (README, Remeshing).
    double target_min_dihedral = 10;
    /// Budget of committed operations (0: 4 per tet of the input) and of wall time (0: none). The time
    /// budget makes the result depend on the machine; the operation budget does not.
    std::uint64_t max_ops = 0;
    double max_seconds = 0;
    bool relocate = true, flip = true, collapse = true, split = true;
    /// Called after every committed operation with its name (fuzz driver and tests run the checkers).
    std::function<void(const char*)> after_op;
};

struct RemeshStats {
    Quality before, after;
    std::uint64_t relocations = 0, flips_23 = 0, flips_32 = 0, collapses = 0, splits = 0;
    std::uint64_t pops = 0;
    std::uint64_t chart_refusals = 0;  ///< candidate operations skipped because their tets' charts differ
    bool budget_hit = false;
    double seconds = 0;
    [[nodiscard]] std::uint64_t ops() const { return relocations + flips_23 + flips_32 + collapses + splits; }
};

/// Remeshes m in place. Pre: m is valid, emb is the embedding of a complex in m and receives m's changes
/// (m.listener is emb, or a listener forwarding to it). Post: m valid, emb valid if it was, no tet
/// inverted in XYZ or in its chart; the complex is unchanged.
RemeshStats remesh(TetMesh& m, const Embedding& emb, const RemeshOptions& opt = {});

}  // namespace hexc::remesh
