#pragma once
/// build_complex: the embedded motorcycle complex (a T-mesh, paper Sec. 3.1-3.3) rebuilt from a tet mesh,
/// its per-tet charts (exact, or TetMesh::tet_uvw's doubles taken as exact) and its wall faces, the way
/// REFERENCE-NOTES §2.2-§2.5/§2.7 describe it. Charts may differ across faces by transitions (engine/param):
/// each block is re-expressed in one chart while it is flooded, and each interior patch records the
/// rotation between its two blocks' charts (Complex::patch_rotation).
///
/// Steps, each one function in build_complex.cpp, in this order (the first rule broken is reported):
///   1. input ids: walls (half-faces or vertex triples), features       "wall face 40 (vertices 1 2 3) ..."
///   2. charts: exact values (BuildInput::exact_uvw or the doubles); every tet positive in UVW (exact);
///      every interior face's transition fitted exactly (one of the 24 cube rotations + a translation);
///      singular edges from the holonomy and the parametric angle sum (param/singular.hpp)
///                                                                        "tet 17 face 2 (...): the charts ..."
///  2b. feature consistency (REFERENCE-NOTES §1.1, the reference's makeFeaturesConsistent): an edge on a
///      number of feature faces other than 0 and 2, or on 2 whose normal axes differ (compared in one
///      chart, carried round the edge's ring by the transitions' rotations), becomes a feature edge; a
///      vertex on a number of feature edges other than 0 and 2 becomes a feature vertex, and so does one
///      on exactly 2 that (i) also has 2 singular edges that are no feature edges (singular as in the
///      reference: interior holonomy or a concave 270° boundary edge), (ii) where the 2 do not continue
///      each other (directions other than d and -d, carried into one chart across the vertex star), or
///      (iii) where the feature faces at the vertex and the curve's direction span only one axis (the
///      curve pierces a feature surface). Decision: (iii) needs at least one feature face. The reference
///      also applies it with none, which makes every vertex of an isolated feature curve (one inside a
///      block's side or volume, with no feature surface at it) a feature vertex, hence a node: a straight
///      curve of regular vertices would become a chain of one-edge arcs, which no reduction removes (the
///      reducer keeps feature nodes) and which the generator's complexes (isolated feature arcs) do not
///      have. Model::feature_edges/feature_verts hold the given and the derived marks (BuildStats counts
///      the derived ones).
///   3. wall set = given walls + boundary faces; an interior edge on exactly one wall face is a wall
///      ending inside a block; a singular edge on no wall lies inside a block
///                                                                        "edge 5 (vertices 3 8): ... dangling"
///   4. blocks: flood tets across non-wall faces, seeds by increasing tet id (block ids ordered by their
///      smallest tet); each tet reached is re-expressed in the chart of the tet it was reached from, so the
///      block lives in its seed's chart; a non-wall face whose two sides then disagree means the chart does
///      not close up inside the block: a toroidal block ("toroidal block 3: ..."). A wall with one block on
///      both sides, or a vertex with two uvw in one block chart (a block touching itself along an arc or
///      at a node only), is a self-adjacent block. Both are cut (BuildOptions::split_blocks,
///      split_blocks.hpp) and the build starts again on the cut model: a toroidal block along the axis its
///      holonomy translates and its rotation fixes (a screw's quarter or half turn about that axis
///      included), a wall face across the axis where its two sides' corners are farthest apart, a vertex
///      along the axis where its two values differ most. Refused, as no iso-plane family of one axis cuts
///      them: a toroidal block whose holonomy is no translation along an axis its rotation fixes (the loop
///      turns in the chart: a rotation about another axis, or a shift along two axes), and a block on
///      both sides of a wall whose two sides overlap along every axis (e.g. the same chart on both)
///   5. per block: wall half-faces axis-aligned (normal of dimension 1), filed under ±U/±V/±W; every one on
///      its side of the block's UVW bounding box (the block is a cuboid); block edges where the
///      neighbouring wall half-face around an edge (rotating through the block) has another normal;
///      6 sides, 12 edges, 8 corners                                      "block 3: 7 corners, expected 8"
///   6. arc edges = block edges ∪ edges on more than two wall faces (T-junction arcs, singular edges);
///      every feature edge and every singular edge must be one. Nodes = vertices with more than two arc
///      edges, plus feature vertices and singular vertices (not 0 or 2 interior singular edges); exactly
///      one arc edge is refused                                           "vertex 12: one arc edge ..."
///   7. a block in two sectors around an arc edge or a node with one chart value there (REFERENCE-NOTES
///      §2.4 tests (b), (c)) is refused; with two values it was cut in step 4, and a cuboid block with
///      positive tets covers its box once, so this is a guard that no valid input reaches
///   8. arcs = maximal chains of arc edges between nodes, numbered by their smallest edge; halfarc 0 runs
///      along that edge's edge_vert[0] -> edge_vert[1]
///   9. patches = floods of wall half-faces across non-arc edges on one side, numbered block by block
///      (then by smallest half-face); halfpatch 0 faces the lower block id (the inside block for a
///      boundary patch). patch_rotation = the transition from block 0's chart to block 1's, equal at every
///      face of the patch. The cycle of halfpatch 0 (normal out of block 0) starts at the patch corner
///      with the least in-plane coordinates of block 0's chart; sides are the runs of equal direction
///      (exactly 4)
///  10. block frames (corners by bit, edge arcs in +axis order, side patches, T-junction arcs and nodes),
///      flags (boundary, feature; singular: arcs of interior singular edges), arc_param_length,
///      mark_critical (boundary creases are found there, from the patches)
///  11. the embedding (set_block/set_halfpatch/set_arc/set_node, fit_cells, rebuild); then tet_uvw is
///      rewritten to the block charts (rounded to nearest) where a tet's chart changed
///
/// Determinism: every loop runs over ids in increasing order or over flood queues seeded that way; no
/// unordered container's order reaches the output.
///
/// Splitting (REFERENCE-NOTES §2.6): the reference traces one iso-surface per toroidal or self-adjacent
/// block, tet by tet, through the transitions; here the block's developed chart from the flood gives the
/// iso-surface directly (every tet of the block is in one chart, the seam shifted by the period), so the
/// cut is a plain edge-splitting pass on exact rationals followed by a rebuild. Each cut is one rebuild;
/// blocks are cut one at a time, the first found (by the flood order) first. Not supported (refused with a
/// BuildError): the toroidal and self-adjacent cases of step 4 that no iso-plane cuts, closed node-less
/// arcs and annular patches that survive the cuts.
#include <array>
#include <vector>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>

#include "complex/model.hpp"
#include "core/exact.hpp"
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
    /// The exact charts, 4 per tet slot in tet_uvw's layout (io::HexexModel::exact_uvw); tet_uvw must hold
    /// them rounded. Empty: tet_uvw's doubles are the exact values (generated and hand-made meshes).
    std::span<const Vec3Q> exact_uvw;
};

/// What build_complex did beyond building: derived feature marks and block splits.
struct BuildStats {
    std::uint32_t derived_feature_edges = 0;  ///< edges made feature edges by the consistency rules
    std::uint32_t derived_feature_verts = 0;  ///< vertices made feature vertices by them
    std::uint32_t toroidal_splits = 0;        ///< iso-surface cuts of toroidal blocks
    std::uint32_t self_adjacent_splits = 0;   ///< cuts of self-adjacent blocks
    std::uint32_t vertex_contact_splits = 0;  ///< of those, blocks touching themselves only at vertices (arcs, nodes)
    std::uint32_t edges_split = 0;            ///< mesh edges split by the cuts (new vertices)
    std::uint32_t walls_added = 0;            ///< wall faces the cuts added
    std::vector<std::string> splits;          ///< one line per cut, in order
};

struct BuildOptions {
    /// Attach the embedding as the mesh's listener, so later mesh operations keep it in sync. Otherwise the
    /// model's mesh has no listener (a listener the input mesh carried is dropped either way).
    bool attach_embedding = true;
    /// When set, receives the exact block charts: 4 per tet slot, each tet in its block's chart.
    std::vector<Vec3Q>* block_uvw = nullptr;
    /// Cut toroidal and self-adjacent blocks by iso-surfaces (split_blocks.hpp) and rebuild, until none is
    /// left. Off: they are refused with a BuildError naming the block.
    bool split_blocks = true;
    std::uint32_t max_splits = 64;  ///< cuts before giving up (each is a rebuild)
    BuildStats* stats = nullptr;    ///< when set, receives the stats
};

/// Builds the complex and its embedding. The model owns `mesh` (moved in), with tet_uvw in block charts;
/// the feature lists are copied into Model::feature_*. Pre: `mesh` is topologically valid
/// (check_topology). Throws BuildError for invalid or not-yet-supported input (see the steps above),
/// naming the first element and rule broken.
/// Cost: O(T + sum of edge rings + sum of node stars); rational arithmetic where charts differ (fits,
/// block re-expression) and for near-flat tets; the patch cycles sort O(k log k) per patch of k boundary
/// edges. Measured (debug -O1 build): `hexcollapse info` on s15c refined twice (428k tets: read, build,
/// three checkers) takes ~18 s, most of it reading the rationals.
[[nodiscard]] std::unique_ptr<Model> build_complex(TetMesh mesh, const BuildInput& in, const BuildOptions& opt = {});

/// The same with the exact charts moved in (when non-empty, `in.exact_uvw` is ignored), so the builder
/// works on them in place instead of copying ~1.15 kB per tet.
[[nodiscard]] std::unique_ptr<Model> build_complex(TetMesh mesh, std::vector<Vec3Q> exact_uvw, const BuildInput& in,
                                                   const BuildOptions& opt = {});

/// A half-face of the face with vertices {a, b, c} (any order), or NONE if there is no such face.
/// O(ring of edge ab).
[[nodiscard]] HalfFace find_face(const TetMesh& m, Vert a, Vert b, Vert c);

}  // namespace hexc
