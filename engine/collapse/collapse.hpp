#pragma once
/// The collapsing strategy (paper Sec. 6.2): remove every zero element of a quantized T-mesh by embedded
/// collapses, keeping the embedding valid after every operator.
///
///   repeat, highest priority first, until no zero element remains:
///     1 pillow-block collapse     a block with two halfpatches on patches with the same arcs
///     2 pillow-patch collapse     a patch with two arcs (its other two sides collapsed: zero area)
///     3 zero-arc collapse         an arc of length 0 between two distinct nodes; where another zero arc
///                                 joins the same two nodes and no patch holds both (a 2-cycle), the
///                                 block bisection along the two (bisect_block_at_cycle) instead
///     4 zero-patch bisection      an executable quasi-pillow patch (Alg. 3, collapse/bisect.hpp)
///     5 zero-block bisection      an executable quasi-pillow block (Alg. 4, collapse/block_bisect.hpp)
/// This is the reference's code order (REFERENCE-NOTES 4.7), not the paper's (bisections before the
/// zero-arc collapse): engine/DESIGN.md says why.
///
/// Work lists, one per class, hold candidate ids with a key (the order) and are refilled only from the
/// cells around each operation, so no operation rescans the complex; a full rescan happens only when all
/// lists run dry while zero elements remain (then once, before giving up with an error that names a
/// remaining zero element and why nothing applies to it).
///
/// Directions (Sec. 6.2.1, App. A.1): the boundary, feature, singular or critical side is always the
/// stationary one; an element whose both sides are locked waits (and is reported if it never unlocks).
///   - arc collapse (from-node vanishes): locked if the from-node is feature/singular/critical, or on the
///     boundary while the arc is not;
///   - pillow patch: the moving arc must not be feature/singular/critical, nor boundary while the other is not;
///   - pillow block: the vanishing patch must not be on the boundary or a feature surface.
/// Orders: `smallest` (default) takes zero arcs by parametric length, smallest first, and moves the side
/// with less to re-embed (the lower-valence node / arc: "least effort"); `random` shuffles candidates
/// and picks a random unlocked direction (seeded, deterministic); `coordinated` (Sec. 6.2.1, the paper's
/// strategy 3) takes zero arcs smallest first too, but gives every zero arc a preferred direction flooded
/// from the smallest unassigned one across the zero strips of patches (the arcs of a patch side of length
/// 0 and of its opposite side run one way), so a sheet of zero arcs collapses onto one side instead of
/// zig-zagging; a locked preferred direction falls back to the other. Recomputed after a rescan.
///
/// Without a mesh (mesh == nullptr) only the connectivity changes run: a dry run that tells which
/// collapses a quantization needs and whether the strategy can finish (tests, `--dry-run`).
#include <cstdint>
#include <functional>
#include <string>

#include "collapse/connectivity.hpp"
#include "collapse/relax.hpp"
#include "shift/shift.hpp"

namespace hexc::collapse {

enum class Order : std::uint8_t { smallest, random, coordinated };
enum class CheckMode : std::uint8_t { off, end, every };
[[nodiscard]] const char* to_string(Order o);
[[nodiscard]] const char* to_string(CheckMode c);

struct CollapseStats;

struct CollapseOptions {
    Order order = Order::smallest;
    std::uint64_t seed = 1;
    CheckMode check = CheckMode::end;
    /// Remove refinement vertices after every operation (App. A.2, last paragraph).
    bool derefine = true;
    /// Bisect executable quasi-pillow patches (Alg. 3) and blocks (Alg. 4). Off: the run stops at them
    /// (tests that drive the bisections themselves).
    bool bisect = true;
    /// Arc collapses move the node by node_merge (an edge collapse in the tet mesh, shift.hpp) wherever
    /// that keeps the embedding valid, NODEARCPATCHSHIFT elsewhere. Off: NODEARCPATCHSHIFT everywhere (the
    /// paper's way; for comparisons and tests of the shifts).
    bool node_merge = true;
    /// Pillow-patch collapses first shrink the patch by edge collapses in the tet mesh (shrink_pillow_patch,
    /// shift.hpp) where that keeps the embedding valid; the zipper then has fewer faces to shift across.
    bool patch_merge = true;
    /// With node_merge: an arc collapse first merges the arc's inner vertices along it (shrink_arc,
    /// shift.hpp), so fewer NODEARCPATCHSHIFT steps remain.
    bool arc_merge = true;
    /// NODEARCPATCHSHIFT reconnects the arc whose fan needs the fewest rule I/III splits first (shift.hpp);
    /// off: the first fan found (the order before 2026-12-22, for tests of what its refinement caused).
    bool cheapest_fan = true;
    /// Upper bound on operations (a guard against a bug cycling forever; never reached on valid input).
    std::uint64_t max_ops = 10'000'000;
    /// After all collapses, the geometry pass of Sec. 6.2.2 (collapse/relax.hpp): arcs towards shortest
    /// paths, patches towards minimal area, in the parametric metric. Checks follow `check`.
    bool relax = false;
    RelaxOptions relax_opt;
    /// Progress: called after every completed operator (and its de-refinement) with the running counts.
    /// It runs on the collapsing thread between operators, so it must be cheap and must not touch the
    /// complex or the mesh; empty: not called (the default, no cost).
    std::function<void(const CollapseStats&)> on_operator;
};

struct CollapseStats {
    std::uint64_t arc_collapses = 0, patch_collapses = 0, block_collapses = 0;
    std::uint64_t patch_bisections = 0, block_bisections = 0;
    std::uint64_t cycle_bisections = 0;  ///< of block_bisections: along a 2-cycle of zero arcs (bisect_block_at_cycle)
    std::uint64_t rescans = 0;     ///< full rescans after the work lists ran dry
    std::uint64_t refused = 0;     ///< embedded operators that refused before changing anything (locked)
    std::uint64_t checks_run = 0;  ///< invariant checks run (check_embedding + check_tmesh)
    ShiftStats shift;              ///< refinement and shift counts of the embedded collapses
    double derefine_seconds = 0;   ///< time spent in derefine() between operators
    RelaxStats relax;              ///< the geometry pass (relax.ran: it ran)
};

struct CollapseResult {
    bool ok = false;
    std::string error;  ///< why the run stopped, naming the element (empty when ok)
};

/// Collapses every zero element of cx. Pre: cx is a valid T-mesh with a valid quantization; when mesh is
/// given, emb embeds cx in it (and is the mesh's listener). Post on success: no zero element remains,
/// the complex is compacted (dead cells dropped, ids renumbered; `maps` tells where cells went) and valid
/// (check_tmesh after_collapse), and the embedding is valid. On failure the error names the element and
/// the complex and embedding are left valid as of the last completed operation.
CollapseResult collapse_zeros(Complex& cx, TetMesh* mesh, Embedding* emb, const CollapseOptions& opt,
                              CollapseStats& st, CellMaps* maps = nullptr);

}  // namespace hexc::collapse
