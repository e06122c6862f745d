#pragma once
/// Pieces shared by the shift operators' translation units (not part of the public API).
#include <array>
#include <cmath>
#include <vector>

#include "complex/embedding.hpp"
#include "mesh/tet_mesh.hpp"
#include "shift/shift.hpp"

namespace hexc::shift_detail {

/// The toggle of PATCHSHIFT without its checks: every face of c in p leaves p, every other face except
/// local face `exclude_lf` (-1: none) joins p as seen from c's new block, and c moves to p's other block.
/// Pre: c has a face in p, seen from one side; no face of c that joins is in another patch; p interior.
/// Keeps the block anchor of the block c left and p's side-0 anchor, and re-expresses c's parameters in
/// its new block's chart (transport_chart).
void toggle_tet(TetMesh& m, Embedding& emb, Patch p, Tet c, int exclude_lf);

/// Rewrites tet c's four corner parameters into the chart of patch_block[p][1-s] (c is in block s now):
/// corners shared with a neighbour across a face of c in p take that neighbour's values, the others
/// follow by the rotation of the transition (patch_rotation), so the block stays in one chart.
void transport_chart(TetMesh& m, const Embedding& emb, Patch p, int s, Tet c);
/// The same with the neighbour across c's local face lf as the reference (it is already in the chart of
/// patch_block[p][1-s]): for tets that move together, like a dome.
void transport_chart_from(TetMesh& m, const Embedding& emb, Patch p, int s, Tet c, int lf);

/// Whether vertex v lies on no cell but a block: no node, no arc edge, no patch face.
[[nodiscard]] bool free_vertex(const Embedding& emb, Vert v);

/// Records where an operator stopped (for its result's `stage`); returns refinement_failed.
inline ShiftRefusal failed(const char*& stage, const char* what) {
    stage = what;
    return ShiftRefusal::refinement_failed;
}

// ---- shapes (de-refinement and node merges judge collapses by them) ----------------------------------

/// Mean-ratio-like shape measure: 1 for the regular tet, -> 0 for slivers, negative when inverted.
inline double tet_quality(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
    const double vol6 = (b - a).cross(c - a).dot(d - a);
    const double sumsq = (b - a).squaredNorm() + (c - a).squaredNorm() + (d - a).squaredNorm() +
                         (c - b).squaredNorm() + (d - b).squaredNorm() + (d - c).squaredNorm();
    const double l = std::sqrt(sumsq / 6.0);
    return vol6 / (std::sqrt(2.0) * l * l * l);
}

/// The star of a vertex v with its tets' corners gathered once: every candidate collapse of v is scored
/// against the same star, so the positions are read from the mesh once, not once per candidate.
struct StarCorners {
    std::vector<std::array<Vert, 4>> ids;
    std::vector<std::array<Vec3, 4>> pos;
    std::vector<int> lv;  ///< v's corner in each tet
    void gather(const TetMesh& m, const std::vector<Tet>& star, Vert v) {
        ids.resize(star.size()), pos.resize(star.size()), lv.resize(star.size());
        for (std::size_t k = 0; k < star.size(); ++k)
            for (int i = 0; i < 4; ++i) {
                ids[k][i] = m.vert(star[k], i);
                pos[k][i] = m.pos(ids[k][i]);
                if (ids[k][i] == v) lv[k] = i;
            }
    }
};

/// Worst shape in the star after moving v onto x (the tets on edge (v, x) vanish), or before (x invalid);
/// once it is below `stop` the scan ends early (the caller rejects such a move whatever the exact value).
inline double star_quality(const TetMesh& m, const StarCorners& sc, Vert x, double stop = -1e300) {
    double worst = 1e300;
    const Vec3 px = x.valid() ? m.pos(x) : Vec3::Zero();
    for (std::size_t k = 0; k < sc.ids.size(); ++k) {
        const auto& id = sc.ids[k];
        if (x.valid() && (id[0] == x || id[1] == x || id[2] == x || id[3] == x)) continue;
        std::array<Vec3, 4> p = sc.pos[k];
        if (x.valid()) p[sc.lv[k]] = px;
        worst = std::min(worst, tet_quality(p[0], p[1], p[2], p[3]));
        if (worst < stop) break;
    }
    return worst;
}

// ---- the dome lift-off (dome.cpp) ----------------------------------------------------------------------
//
// A dome of patch p at vertex v: the tets of one block at v reachable from a tet t0 (which has a face of p
// through v) across faces through v that are in no patch. Its floor is its faces through v in p, its
// ceiling the faces opposite v; lifting p off v = floor out of p, ceiling into p, the dome's tets to p's
// other block. NODEARCPATCHSHIFT lifts every patch left at the node's old vertex this way; ARCPATCHSHIFT
// across a face with two arc edges lifts the patches around the arc at the skipped vertex.

/// What a dome must respect besides the patches. `keep` (NODEARCPATCHSHIFT: the node's new vertex) may
/// not be a ceiling vertex off the rim (its spoke would have to be split). `wall` (ARCPATCHSHIFT over two
/// arc edges: the crossed face is (v, wall[0], wall[1])) bounds the dome like a patch face but is neither
/// floor nor ceiling: its outer edge is the arc the lifted patch attaches to. Invalid ids: none.
struct DomeLimits {
    Vert keep;
    std::array<Vert, 2> wall{};
};

/// The first element of a dome's ceiling that refinement must free, in scan order.
struct DomeFix {
    enum Kind { none, spoke, face, tet } kind = none;
    Tet t;
    int local = -1;  ///< spoke: the ceiling vertex's local index in t; face: the local face through v
};

/// The dome of t0 at v (see above), flooding stops at patch faces and at the wall.
void dome_of(const TetMesh& m, const Embedding& emb, Vert v, const DomeLimits& lim, Tet t0, std::vector<Tet>& dome);

/// The dome of t0 at v for lifting p and its floor's rim; returns -1 when it cannot be shifted (the
/// floor holds another patch or an arc edge; lim.keep would need its spoke split), else how many ceiling
/// elements refinement must free first (vertices off the rim that are not free, rim-to-rim ceiling edges
/// on a cell, ceiling faces in a patch); `first` (optional) gets the first of them.
int analyse_dome(const TetMesh& m, const Embedding& emb, Patch p, Vert v, const DomeLimits& lim, Tet t0,
                 std::vector<Tet>& dome, std::vector<Vert>& rim, DomeFix* first = nullptr);

/// A tet at v with a face of p through v that sees p from `side`, or invalid.
Tet seed_at(const TetMesh& m, const Embedding& emb, Vert v, Patch p, int side);

/// Lifts patch p off vertex v through the dome of tet t0 (a tet at v with a face of p through v),
/// refining its ceiling first (rules I, II, IV on the dome): a ceiling vertex off the floor's rim that is
/// not free -> split its spoke; a ceiling edge between two rim vertices that lies on a patch or arc ->
/// split the face (v, x, y) 1:3; a ceiling face in a patch -> split its tet 1:4. Re-expresses the moved
/// tets in their new block's chart and keeps the anchors. Returns none, not_incident (t0 has no face of p
/// through v), not_supported (analyse_dome refuses the dome), or refinement_failed (`stage` says where;
/// the embedding is then left invalid). Cost O(dome size · refinement).
ShiftRefusal dome_shift(TetMesh& m, Embedding& emb, Patch p, Vert v, const DomeLimits& lim, Tet t0, ShiftStats& st,
                        DirtyVerts& dirty, const char*& stage);

/// ARCPATCHSHIFT of `moving` across f beside arc `companion` (the pillow-patch zipper): f's edges and apex
/// may lie on the companion (inner vertices only), and edges of f on it stay the companion's, so the moving
/// arc comes to coincide with it there; the moving arc's end anchors are not maintained (the zipper ends
/// with no edges). Otherwise arc_patch_shift with its preconditions and refinement.
ArcPatchShiftResult arc_patch_shift_beside(TetMesh& m, Embedding& emb, Arc moving, HalfFace f, Arc companion,
                                           ShiftStats& st, DirtyVerts& dirty);

}  // namespace hexc::shift_detail
