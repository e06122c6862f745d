#pragma once
/// build_complex: the embedded motorcycle complex (a T-mesh, paper Sec. 3.1-3.3) rebuilt from a tet mesh,
/// its per-tet charts (TetMesh::tet_uvw) and its wall faces, the way REFERENCE-NOTES §2.4/§2.5/§2.7
/// describe it. First part: the transition-free case (every interior face has identical charts on both
/// sides, so each block's chart is its tets' chart).
///
/// Steps, each one function in build_complex.cpp, in this order (the first rule broken is reported):
///   1. input ids: walls (half-faces or vertex triples), features       "wall face 40 (vertices 1 2 3) ..."
///   2. charts: every tet positive in UVW; every interior face's charts identical (face_chart_relation);
///      every vertex has one uvw                                          "tet 17 face 2: charts disagree ..."
///   3. wall set = given walls + boundary faces; an interior edge on exactly one wall face is a wall
///      ending inside a block                                             "edge 5 (vertices 3 8): ... dangling"
///   4. blocks: flood tets across non-wall faces, seeds by increasing tet id (block ids ordered by their
///      smallest tet); a wall with one block on both sides is refused (self-adjacent or dangling)
///   5. per block: wall half-faces axis-aligned (normal of dimension 1), filed under ±U/±V/±W; every one on
///      its side of the block's UVW bounding box (the block is a cuboid); block edges where the
///      neighbouring wall half-face around an edge (rotating through the block) has another normal;
///      6 sides, 12 edges, 8 corners                                      "block 3: 7 corners, expected 8"
///   6. arc edges = block edges ∪ edges on more than two wall faces (T-junction arcs); every feature edge
///      is one. Nodes = vertices with more than two arc edges, plus feature vertices; exactly one arc
///      edge is refused                                                   "vertex 12: one arc edge ..."
///   7. self-adjacency through arcs and nodes (a block in two sectors around an arc edge or a node) is
///      refused: not supported yet
///   8. arcs = maximal chains of arc edges between nodes, numbered by their smallest edge; halfarc 0 runs
///      along that edge's edge_vert[0] -> edge_vert[1]
///   9. patches = floods of wall half-faces across non-arc edges on one side, numbered block by block
///      (then by smallest half-face); halfpatch 0 faces the lower block id (the inside block for a
///      boundary patch). The cycle of halfpatch 0 (normal out of block 0) starts at the patch corner
///      with the least in-plane coordinates; sides are the runs of equal direction (exactly 4)
///  10. block frames (corners by bit, edge arcs in +axis order, side patches, T-junction arcs and nodes),
///      flags (boundary, feature; singular: none without transitions), arc_param_length
///  11. the embedding (set_block/set_halfpatch/set_arc/set_node, fit_cells, rebuild)
///
/// Determinism: every loop runs over ids in increasing order or over flood queues seeded that way; no
/// unordered container's order reaches the output.
///
/// Not yet (each refused with a BuildError saying so): transitions (the chart comparison goes through
/// face_chart_relation, which already names the transition), singular edges, toroidal blocks (closed
/// node-less arcs, annular patches), self-adjacent blocks/patches, exact rational charts.
#include <array>
#include <memory>
#include <span>
#include <stdexcept>

#include "complex/model.hpp"
#include "mesh/tet_mesh.hpp"

namespace hexc {

/// Invalid or unsupported input. what() names the element and the rule, e.g.
/// "block 3: 7 corners, expected 8".
struct BuildError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// The walls and feature marks, as ids of the mesh handed to build_complex (a HexexModel's wall_hf,
/// feature_* fit directly). Orientation is ignored everywhere: a face is named by either half-face.
struct BuildInput {
    std::span<const HalfFace> walls;                       ///< a half-face of each interior or boundary wall
    std::span<const std::array<Vert, 3>> wall_triangles;   ///< further walls as vertex triples, any order
    std::span<const Vert> feature_verts;                   ///< become nodes
    std::span<const Edge> feature_edges;                   ///< must be arc edges; their arcs get flag_feature
    std::span<const HalfFace> feature_faces;               ///< must be walls; their patches get flag_feature
};

struct BuildOptions {
    /// Attach the embedding as the mesh's listener, so later mesh operations keep it in sync. Otherwise the
    /// model's mesh has no listener (a listener the input mesh carried is dropped either way).
    bool attach_embedding = true;
};

/// Builds the complex and its embedding. The model owns `mesh` (moved in); the feature lists are copied
/// into Model::feature_*. Pre: `mesh` is topologically valid (check_topology). Throws BuildError for
/// invalid or not-yet-supported input (see the steps above), naming the first element and rule broken.
/// Cost: O(T + sum of edge rings of arc edges + sum of node stars); the patch cycles sort O(k log k) per
/// patch of k boundary edges.
[[nodiscard]] std::unique_ptr<Model> build_complex(TetMesh mesh, const BuildInput& in, const BuildOptions& opt = {});

/// A half-face of the face with vertices {a, b, c} (any order), or NONE if there is no such face.
/// O(ring of edge ab).
[[nodiscard]] HalfFace find_face(const TetMesh& m, Vert a, Vert b, Vert c);

}  // namespace hexc
