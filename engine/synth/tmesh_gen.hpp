#pragma once
/// generate_tmesh: a synthetic input for everything downstream of the complex builder — a random
/// axis-aligned T-mesh (kd-split boxes in a union of unit macro cells), tetrahedralized by TetGen with the
/// complex embedded exactly: every patch is one TetGen facet (T-nodes are polygon vertices, so facets
/// conform), every block one TetGen region. Charts are the identity (tet_uvw = positions).
/// Deterministic: the same options give byte-identical mesh and complex arrays.
///
/// The T-mesh (all coordinates are integer multiples of a dyadic grid step, so every double is exact):
///   blocks  = the leaf boxes;
///   nodes   = every box corner, plus every point where box edges of the two sides of a plane cross
///             (a '+' crossing inside a plane is not a box corner but four arcs meet there);
///   arcs    = box edges cut at every node lying on them, oriented along + their axis
///             (arc_node[a][0] has the lower coordinate);
///   patches = per axis-aligned plane, the overlay of the box faces of both sides (one side on the
///             domain boundary); each overlay cell is a rectangle, one patch. Interior patch: block 0 on
///             the - side of the plane (the cycle's normal is + axis); boundary patch: {b, NONE}.
/// Block side s of BlockFrame is the side whose outward normal is Dir(s); axis k of a block's chart is
/// world axis k.
///
/// Features (TMeshOptions::features), kept simple and in the spirit of paper App. B:
///   - 1-2 interior split planes are feature surfaces: their interior patches get flag_feature;
///   - feature arcs: the boundary curves of those feature regions (an arc whose feature patches are not
///     exactly the two coplanar patches of one feature plane: region rims, where the region meets the
///     domain boundary, intersections of two feature planes), plus 1-2 random interior arcs;
///   - feature nodes: the ends and corners of feature curves (a node with a feature arc count other than
///     2, or with two non-collinear ones), plus one random interior node.
/// Singularities (TMeshOptions::singular): 1-3 random interior arcs get flag_singular (to stay fixed).
/// flag_boundary: patches with one block, the arcs of their cycles, those arcs' nodes, and blocks that
/// have a boundary patch. flag_critical: complex/critical.hpp (mark_critical), run on the finished complex.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "complex/model.hpp"

namespace hexc::synth {

enum class Domain {
    box,    ///< [0,1]^3
    L,      ///< 3 cells of a 2x2x1 grid
    U,      ///< 5 cells of a 3x2x1 grid
    frame,  ///< 8 cells of a 3x3x1 grid, the middle one missing (genus 1)
};
[[nodiscard]] const char* to_string(Domain d);

struct TMeshOptions {
    std::uint32_t blocks = 8;           ///< leaves of the kd-split (macro cells count); >= number of macro cells
    std::uint32_t target_tets = 5000;   ///< approximate (TetGen's -a bound is calibrated towards it)
    std::uint64_t seed = 1;
    Domain domain = Domain::box;
    /// Cut the domain by global planes instead of kd-splits: a conforming complex (no T-junctions) with
    /// about `blocks` blocks, whose zero-arc collapses need no bisection.
    bool conforming = false;
    bool features = false;
    bool singular = false;
    double radius_edge = 1.414;         ///< TetGen quality bound (-q)
    /// Attach the embedding as the mesh's listener (as build_complex does), so later mesh operations keep
    /// it in sync.
    bool attach_embedding = true;
    /// Hand-made T-meshes: when not empty, these boxes (lo x y z, hi x y z, integer coordinates, one
    /// block each) are the blocks instead of the kd-split of `domain` (`blocks`, `conforming` unused).
    /// Pre: their interiors are disjoint (checked) and their union is face-connected (the domain).
    std::vector<std::array<std::int32_t, 6>> boxes{};
};

struct LeafBox {
    Vec3 min, max;
    Block block;
};

struct TMeshInfo {
    double grid_step = 0;                                 ///< every split coordinate is a multiple of it
    std::array<std::vector<double>, 3> coords;            ///< per axis: sorted distinct box coordinates
    /// Per axis and coordinate: flag_boundary / flag_feature / flag_singular when a boundary patch,
    /// feature cell or singular arc fixes that coordinate (the planes a valid quantization separates).
    std::array<std::vector<std::uint8_t>, 3> coord_flags;
    std::vector<std::array<std::uint32_t, 3>> node_coord;  ///< per node: index into coords per axis
    std::vector<LeafBox> boxes;                           ///< indexed by block id
    // ---- the TetGen runs ----
    std::string switches;             ///< of the refinement run that was kept (stage 1 is always -pYAQ)
    std::uint32_t tetgen_runs = 0;    ///< refinement runs calibrating -a (1..4)
    std::uint32_t snapped_verts = 0;  ///< Steiner points TetGen put off their plane by rounding (snapped)
};

struct GeneratedTMesh {
    std::unique_ptr<Model> model;
    TMeshInfo info;
};

/// Builds the boxes, the complex, the TetGen mesh and the embedding (rebuilt). Model::feature_* hold the
/// images of the feature cells (node vertices, arc edges, side-0 half-faces of feature patches).
/// TetGen runs in two stages: the PLC's constrained tetrahedralization without boundary Steiner points
/// (-pYA), then quality refinement of that mesh (-rq<radius_edge>a<max volume>A), where Steiner points
/// on facets and segments are allowed; -a is calibrated towards target_tets in up to 4 refinement runs.
/// Plain -p is avoided: TetGen 1.5.0 aborts (a failed assert) in its facet recovery on some T-mesh PLCs.
/// Tet counts are not bounded below by the target: each block needs some tets, so many blocks at a small
/// target give more (about 40 per block at 2000 blocks).
/// Throws std::invalid_argument for bad options, std::runtime_error if TetGen fails or its output
/// cannot be embedded exactly. Cost: O(blocks^2) for the splits plus TetGen.
[[nodiscard]] GeneratedTMesh generate_tmesh(const TMeshOptions& opt);

/// Sets every arc_length from a per-axis monotone non-decreasing integer map of info.coords: map[0] = 0,
/// each increment 0 with probability zero_probability (zero arcs), else 1..3; two distinct coordinates
/// that are both flagged in coord_flags always map to different integers, so boundaries, features and
/// singular arcs stay separated (paper Sec. 6.2, App. B) and the quantization is valid: an arc's length
/// is map(end) - map(start) along its axis, so opposite patch sides and parallel block edges agree.
/// zero_probability = 0 gives a valid zero-free quantization.
/// Pre: cx is the complex generate_tmesh built with this info.
void random_quantization(const TMeshInfo& info, Complex& cx, std::uint64_t seed, double zero_probability);

/// Sets every arc_length from given per-axis integer maps of info.coords (map[k][i] for coords[k][i]):
/// an arc's length is |map(end) - map(start)| along its axis. Valid when each map is non-decreasing and
/// separates what coord_flags marks (the caller's business: tests build exact zero configurations).
/// Throws std::invalid_argument when a map's size is not the axis's coordinate count.
void quantization_from_maps(const TMeshInfo& info, Complex& cx, const std::array<std::vector<std::int32_t>, 3>& map);

}  // namespace hexc::synth
