#pragma once
/// Separation (REFERENCE-NOTES §3.2 item 4; paper §6.2, App. B): under the quantization no two distinct
/// critical entities (entities.hpp) may come together where the complex does not already join them —
/// otherwise the collapse stage meets a zero element between two stationary marked cells.
///
/// How it is decided (our own formulation, exact rather than a path search): the quantization makes each
/// block the integer box [0, L] of its chart and each patch an integer rectangle on its side. Take every
/// integer point of every patch (patch, i, j); inside one block, two such points with the same block
/// coordinates are one point of the collapsed space (for a positive block that is just the arcs and nodes
/// patches share; a zero extent — a zero arc, a zero patch, a block of zero thickness — is what makes
/// points of structurally different cells coincide), and across blocks a patch's points are shared, so
/// the points of the collapsed space are the classes of a union-find. A point lies in an entity's closed
/// image when one of its carriers (the node, arc or patch whose open image holds it) lies in the entity's
/// closure. Two distinct entities that meet at a point violate separation unless some carrier there lies
/// in both closures (they meet where the complex joins them: a link on its region, a link at its end node).
/// Integer boxes meet iff they share an integer point, so checking integer points is exact; monotone
/// zero-displacement paths (the reference's search) are exactly such coincidences.
/// Not checked: an entity folding onto itself (e.g. one region on both sides of a zero-thickness plate
/// with no crease between); creases are links, so the usual plate is caught through its edges.
#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "complex/complex.hpp"
#include "complex/embedding.hpp"  // CellRef
#include "quantize/block_geometry.hpp"
#include "quantize/entities.hpp"

namespace hexc {

/// An integer point (i, j) of a patch: i along side 0's direction, j along side 1's, from the start of side 0.
struct PatchPoint {
    Patch p;
    std::int64_t i = 0, j = 0;
};

struct SeparationViolation {
    std::uint32_t e = NONE, f = NONE;  ///< the two entities, e < f
    Block block;                       ///< where they meet: a block and the point in its frame
    IVec3 at{0, 0, 0};
    /// Why they meet: carrier from_cell (in e's closure) at points.front() is identified with carrier to_cell
    /// (in f's closure) at points.back() through points[k] ~ points[k+1] having equal coordinates in block
    /// via[k]. The quantizer turns the chain into a cut (quantize.cpp).
    CellRef from_cell, to_cell;
    std::vector<PatchPoint> points;
    std::vector<Block> via;
};

struct SeparationResult {
    std::vector<SeparationViolation> violations;  ///< one per entity pair, in order of discovery (deterministic)
    std::uint64_t points = 0;                     ///< integer patch points examined
    std::string invalid;  ///< non-empty when the quantization is no consistent block geometry (nothing checked)
    std::string skipped;  ///< non-empty when there are more than kMaxSeparationPoints points (nothing checked)
};

/// The check holds ~60 bytes per integer patch point (union-find, class sort, per-block coordinates);
/// beyond this many (~2 GB) it refuses rather than exhaust memory.
inline constexpr std::uint64_t kMaxSeparationPoints = 30'000'000;

/// Pre: the quantization passes check_tmesh's quantization phase; ce = critical_entities(cx).
/// Stops after max_violations pairs. Cost: O(P log P) for P = Σ over patches of (W+1)(H+1) integer points
/// (small for coarse quantizations; about the quantized surface area in general).
[[nodiscard]] SeparationResult check_separation(const Complex& cx, const CriticalEntities& ce,
                                                std::size_t max_violations = std::numeric_limits<std::size_t>::max());

/// Carriers of a patch point: the patch for an interior point, else the nodes at that offset of the sides
/// it lies on and the arcs whose open extent holds it (several when zero arcs stack nodes). Appends to out.
/// Pre: W, H are the patch's side sums.
void point_carriers(const Complex& cx, const PatchPoint& q, std::int64_t w, std::int64_t h, std::vector<CellRef>& out);

}  // namespace hexc
