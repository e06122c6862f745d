#pragma once
/// The geometry pass of paper Sec. 6.2.2: after all collapses, pull each arc towards a shortest path and
/// each patch towards a minimal surface in the parametric metric, discretely and incrementally, with the
/// main shift operators only (engine/shift), so the homotopy class of every cell is kept by construction
/// and every step leaves the embedding valid.
///
/// The metric: lengths and areas of mesh edges and faces in their tets' charts (TetMesh::tet_uvw). The
/// transitions between charts are rigid, so an edge's or face's measure is the same in every tet that
/// holds it.
///
///   arcs     ARCPATCHSHIFT across a face f = (u, v, w) whose edges (u, v), (v, w) are on the arc: the
///            arc takes (u, w) instead, which shortens it by |uv| + |vw| - |uw| (the triangle inequality;
///            with rule III the arc runs through f's centroid, still shorter). The one-edge shift always
///            lengthens the arc and is never used. v must be an inner arc vertex (nodes do not move);
///            feature, singular and critical arcs stay, boundary arcs move only across boundary faces
///            (the operator's own locks, App. A.1).
///
///                 u                       u
///                 | .                      .
///                 |   .  f     ->            .     the arc skips v; the patches at v are lifted off it
///                 v----w                  v    w   through their domes (the operator's own step)
///                      |                       |
///
///   patches  PATCHSHIFT through a tet c with k = 2 or 3 faces on the patch (seen from one side) when its
///            4 - k other faces have less total parametric area, and only when the toggle needs no
///            refinement (for k = 2 the edge leaving p is interior to p and the joining one free; for
///            k = 3 the vertex leaving p is inside p only): refining would shift the 1:4 child across
///            one face and grow the patch instead. Never a boundary or feature patch.
///
/// Work lists: every live, movable arc (by id), then every interior non-feature patch (by id); an arc
/// that moved re-queues the arcs of its patches, a patch that moved the patches sharing an arc with it;
/// within a patch, a tet that moved queues its face neighbours. A shift is tried only for a relative gain
/// above RelaxOptions::min_gain, so total length (then area) strictly drops and the pass ends; the budget
/// bounds it anyway. Deterministic: fixed orders, no randomness, no timing.
///
/// A shift that fails after refining (ShiftRefusal::refinement_failed) may leave the embedding invalid:
/// the pass then restores the mesh and the embedding as they were before it and runs again without that
/// shift (at most kMaxRollbacks times, then it gives up and keeps the restored state).
#include <cstdint>
#include <string>

#include "complex/complex.hpp"
#include "complex/embedding.hpp"
#include "mesh/tet_mesh.hpp"
#include "shift/shift.hpp"

namespace hexc::collapse {

struct RelaxOptions {
    /// check_embedding and check_tmesh after every shift (CheckMode::every of the collapse).
    bool check_every = false;
    /// Remove the shifts' refinement vertices after each shift and once at the end (derefine).
    bool derefine = true;
    /// Upper bound on completed shifts (arcs and patches together).
    std::uint64_t max_shifts = 200'000;
    /// A shift is tried when it shrinks the measure it acts on by more than this fraction of the removed
    /// edges' length (faces' area): numerically straight arcs and flat patches are left alone.
    double min_gain = 1e-4;
};

struct RelaxStats {
    std::uint64_t arc_shifts = 0, patch_shifts = 0;
    std::uint64_t refused = 0;    ///< shifts the operators refused before changing anything
    std::uint64_t rollbacks = 0;  ///< restarts after a shift failed mid-way (refinement_failed)
    std::uint64_t checks_run = 0;
    double length_before = 0, length_after = 0;  ///< total parametric arc length (every arc)
    double area_before = 0, area_after = 0;      ///< total parametric patch area (every patch)
    double seconds = 0;
    ShiftStats shift;  ///< the operators' refinement and de-refinement counts
    bool ran = false;  ///< the pass ran (stats are meaningful)
};

struct RelaxResult {
    bool ok = true;
    std::string error;  ///< a check that failed after a shift (check_every), naming the shift
};

/// Total parametric length of the arc edges of emb. O(mesh edges).
[[nodiscard]] double total_arc_length(const TetMesh& m, const Embedding& emb);
/// Total parametric area of the patch faces of emb (each face once). O(mesh faces).
[[nodiscard]] double total_patch_area(const TetMesh& m, const Embedding& emb);

/// Pre: emb embeds cx in m validly and is m's listener (directly or behind a CheckingListener); the
/// complex is final (relax changes only the embedding and the mesh). Post: the embedding is valid (when
/// ok), no arc is longer and, up to the domes of arc shifts, no patch larger; the complex is unchanged.
/// Cost: O(mesh) for the totals and the initial lists, plus O(local) per shift; a rollback copies the
/// mesh and the embedding.
RelaxResult relax_geometry(const Complex& cx, TetMesh& m, Embedding& emb, const RelaxOptions& opt, RelaxStats& st);

}  // namespace hexc::collapse
