#pragma once
/// Hex mesh extraction from a blockwise integer-grid map (paper Sec. 7.4; REFERENCE-NOTES §5 "Hex
/// extraction"): one vertex per integer point, one hex per unit cell of each block's cuboid.
///
/// A vertex is named by the lowest-dimensional cell it lies on, so the blocks share it without any
/// geometric matching: a node (id), an arc point (arc, offset 1..len-1), a patch point (patch, (i, j) of
/// the patch's own (s, t) rectangle), a block point (block, (i, j, k) inside its cuboid). Its XYZ comes from
/// that cell's own map: node vertex; arc polyline at offset/len of its length fraction; point location
/// among the patch's mapped triangles; point location among the block's mapped tets; barycentric
/// interpolation of XYZ. A point outside every mapped simplex (only where a map stayed inverted) takes
/// the simplex with the largest least barycentric coordinate (clamped) and is counted.
///
/// Hexes are in VTK order: bottom (0,0,0) (1,0,0) (1,1,0) (0,1,0), then the top, in the block's chart,
/// which is orientation-preserving (tets are positive in both XYZ and UVW).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "complex/complex.hpp"
#include "igm/igm.hpp"

namespace hexc::hex {

struct HexMesh {
    std::vector<Vec3> pos;
    std::vector<std::uint8_t> vert_dim;    ///< 0 node, 1 arc, 2 patch, 3 block
    std::vector<std::uint32_t> vert_cell;  ///< the cell's id
    std::vector<std::uint8_t> vert_flags;  ///< the cell's CellFlag bits (boundary, feature, singular)
    std::vector<std::array<std::uint32_t, 8>> hexes;
    std::vector<Block> hex_block;
    /// Every unit square of every patch, once, oriented out of patch_block[p][0] (out of the domain on the
    /// boundary): the faces that carry boundary and feature membership.
    std::vector<std::array<std::uint32_t, 4>> quads;
    std::vector<Patch> quad_patch;
    std::vector<std::uint8_t> quad_flags;  ///< the patch's flags
    std::uint32_t unlocated = 0;           ///< grid points outside every mapped simplex (fallback used)

    [[nodiscard]] std::uint32_t n_verts() const { return static_cast<std::uint32_t>(pos.size()); }
    [[nodiscard]] std::uint32_t n_hexes() const { return static_cast<std::uint32_t>(hexes.size()); }
};

/// Pre: `map` = compute_igm of a model with complex `cx`. Throws std::runtime_error naming the block and
/// grid point if a boundary grid point lies on no node, arc or patch (an inconsistent map), or a block has
/// 2^21 or more cells along an axis (the grid tables' key).
/// Cost: O(grid points + Σ simplices · integer points in their bounding boxes).
[[nodiscard]] HexMesh extract_hexes(const igm::IntegerGridMap& map, const Complex& cx);

/// Hex count of the quantization: Σ over blocks of the product of the axis lengths.
[[nodiscard]] std::uint64_t expected_hexes(const igm::IntegerGridMap& map);

/// Scaled Jacobian of a hex in VTK order: the least, over the 8 corners, of det of the three unit edge
/// vectors leaving the corner (oriented along +axes). 1 for a cube, <= 0 for an inverted corner.
[[nodiscard]] double scaled_jacobian(const std::array<Vec3, 8>& p);

struct Quality {
    std::uint32_t hexes = 0, inverted = 0;  ///< inverted: scaled Jacobian <= 0
    double min_scaled_jacobian = 0, avg_scaled_jacobian = 0;
    /// Scaled Jacobian distribution: bin i counts hexes with SJ in [-1 + i/10, -1 + (i+1)/10), the last bin
    /// includes 1 (the dataset report's histogram; 20 counters instead of one value per hex).
    static constexpr int kSjBins = 20;
    std::array<std::uint32_t, kSjBins> sj_histogram{};
};
[[nodiscard]] Quality hex_quality(const HexMesh& h);

/// Optional smoothing that keeps boundary and features: every vertex off the domain's boundary (faces of
/// one hex) and off features (a feature cell, or a quad of a feature patch) moves — block, interior patch,
/// arc and node vertices alike: inside the domain their cells' images constrain nothing — each to the
/// average of its hex-edge neighbours. With `surfaces` (the map the mesh was extracted from), the kept
/// vertices slide too, on their own cell's image: a patch vertex to the average of its neighbours in the
/// patch's quads, projected onto the patch's triangles (XYZ), an arc vertex to the average of its two
/// neighbours along the arc, projected onto the arc's polyline; with `cx` (the complex the map is of) a
/// node on two fixed arcs (crease, feature or singular curve) slides along them and a node on no fixed arc
/// on its boundary and feature patches, while feature, singular and critical nodes stay — so boundary and
/// feature surfaces and curves keep their shape and the hexes stay aligned to them. A move is kept only if
/// the vertex's hexes count no more inverted ones and, at the same count, their least scaled Jacobian does
/// not drop (for a node also their summed scaled Jacobian: at coarse resolutions nodes are most vertices)
/// — so no hex gets inverted and inverted hexes can only get better. After each round the corners
/// of hexes still inverted take compass steps (on their cells) that lower Σ over their hexes' corners of the
/// squared shortfall below a scaled Jacobian of 0.05, again adding no inverted hex. Where hexes are still
/// inverted after the rounds (a tangle in which every single move inverts a neighbour's hex), a rescue
/// pass runs up to `rounds` more rounds of the compass on the inverted hexes' corners and their neighbours
/// with only "less tangled" as the rule, then the averaging; it is kept only if the whole mesh ends with
/// fewer inverted hexes, else every position is put back.
/// Vertices in id order, `rounds` passes: deterministic. Returns the moves kept.
/// Cost: O(rounds · (hexes + Σ over kept vertices of their cell's simplices) + hexes log hexes).
std::uint32_t smooth_hexes(HexMesh& h, std::uint32_t rounds, const igm::IntegerGridMap* surfaces = nullptr,
                           const Complex* cx = nullptr);

/// Why a hex stays inverted: each corner's freedom under smooth_hexes' rules, and, when the only corners
/// that may move slide along arcs, the best scaled Jacobian over every combination of points of their
/// arcs' polylines (a discrete search of what no smoothing can beat by more than the polylines' spacing).
struct InvertedHex {
    enum class Freedom : std::uint8_t { fixed, arc, patch, free };
    struct Corner {
        std::uint32_t vertex = 0;
        std::uint8_t dim = 0;          ///< the vertex's cell dimension (0 node ... 3 block)
        Freedom freedom = Freedom::fixed;
        double jacobian = 0;           ///< the corner's scaled Jacobian now
    };
    std::uint32_t hex = 0;
    Block block;
    double scaled_jacobian = 0;
    std::array<Corner, 8> corners{};
    bool searched = false;   ///< every movable corner slides on arcs and the candidates were enumerated
    double best = 0;         ///< when searched: the best scaled Jacobian over the arc points (>= scaled_jacobian)
    std::uint64_t tried = 0; ///< candidate placements scored
};
/// Every inverted hex (scaled Jacobian <= 0) of h with the diagnosis above; `surfaces` and `cx` as for
/// smooth_hexes (without them no kept vertex slides). The search runs when at most 3 corners are movable,
/// all on arcs, and at most `max_tries` placements exist. Read-only. Cost: O(hexes + Σ tried).
[[nodiscard]] std::vector<InvertedHex> explain_inverted(const HexMesh& h, const igm::IntegerGridMap* surfaces = nullptr,
                                                        const Complex* cx = nullptr, std::uint64_t max_tries = 1'000'000);

struct Conformity {
    std::uint32_t interior_quads = 0;   ///< shared by exactly two hexes
    std::uint32_t boundary_quads = 0;   ///< in exactly one hex
    std::uint32_t bad_quads = 0;        ///< in more than two hexes, or a hex with repeated vertices
    std::uint32_t boundary_not_on_patch = 0;  ///< one-hex quads that are not a boundary patch's quad
    std::uint32_t patch_quads_not_faces = 0;  ///< patch quads that are no hex face (or, on the boundary, of two)
    [[nodiscard]] bool ok() const { return bad_quads == 0 && boundary_not_on_patch == 0 && patch_quads_not_faces == 0; }
};
/// Conformity: every hex face is shared by two hexes or lies on the boundary, and the boundary faces are
/// exactly the boundary patches' quads; every interior patch quad is a face of two hexes. O(H log H).
[[nodiscard]] Conformity check_conforming(const HexMesh& h, const Complex& cx);

}  // namespace hexc::hex
