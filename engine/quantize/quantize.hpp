#pragma once
/// quantize: integer arc lengths for a built complex (issue 7; REFERENCE-NOTES §3), valid under
/// check_quantization: opposite patch sides equal, cuboid blocks, every critical link >= 1, and separation
/// of the critical entities (separation.hpp).
///
/// Algorithm (ours): an integer program (ilp.hpp: GLPK, or Cbc when configured so), with separation as
/// lazy constraints, cutting-plane style.
///   variables   x_a >= min_arc_length (default 0) integer, one per arc;
///   rows        Σ side k - Σ side k+2 = 0 for every patch and k = 0, 1; Σ_{a in link} x_a >= 1 per
///               critical link; the cuts found so far;
///   objective   coarsest: min Σ x_a (the paper's stress test: as few hex layers as the constraints allow);
///               hexes N: min Σ |x_a - s L_a| with L_a = arc_param_length and s = ∛(N / Σ_b Π_k L_b,k),
///               the parametric block volumes scaled so the hex count approaches N.
///   loop        solve; run check_separation; for every violating pair add one cut; until none is left.
/// A cut comes from the identification chain the check reports: where two points of different cells
/// coincide in a block, compare, per axis, the level of each carrier as a linear form in x (node positions
/// along the block's spanning tree, block_geometry.hpp); an axis where the two levels differ structurally
/// (their forms differ on the parametric lengths, a valid positive quantization) but coincide now is a
/// zero extent the separation needs opened: the cut is Σ over such axes of ±(level difference) >= 1, the
/// sign taken from the parametric order. When no axis qualifies (parametrically coplanar levels), the
/// fallback cut asks one of the zero arcs of the blocks on the chain to open. Each cut excludes the current
/// solution, so no cut repeats and the loop terminates.
/// Deterministic: the model is built in id order and the solver runs single-threaded.
#include <cstdint>
#include <stdexcept>

#include "complex/complex.hpp"
#include "quantize/check_quantization.hpp"

namespace hexc {

struct QuantizeError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

struct QuantizeOptions {
    enum class Mode : std::uint8_t { coarsest, hexes };
    Mode mode = Mode::coarsest;
    std::uint64_t hexes = 0;            ///< target hex count (Mode::hexes), >= 1
    std::uint32_t max_rounds = 1000;    ///< solve/check rounds before giving up (QuantizeError)
    double seconds_per_solve = 60;      ///< solver time limit per ILP (a safety net; see Ilp::seconds)
    double hexes_gap = 0.01;            ///< Mode::hexes: relative optimality gap accepted (deviation Σ|x - sL|)
    int node_limit = 500;               ///< Mode::hexes: branch-and-bound nodes per ILP once a solution exists
    /// Lower bound on every arc length: 0 (zero elements allowed), or 1 for a strictly positive
    /// quantization (the block-structured mode of Sec. 8.5 re-quantizes a collapsed complex so).
    std::int32_t min_arc_length = 0;
};

struct QuantizeStats {
    std::uint32_t rounds = 0;          ///< ILP solves
    std::uint32_t cuts = 0;            ///< separation cuts added
    std::uint32_t fallback_cuts = 0;   ///< of those, zero-arc fallbacks
    double scale = 0;                  ///< s (Mode::hexes)
    double seconds_solve = 0, seconds_check = 0, seconds = 0;
    ZeroCounts zeros;                  ///< of the result (hexes = its hex count)
};

/// Sets cx.arc_length to a valid quantization. Pre: cx is built (frames, flags, critical marks,
/// arc_param_length > 0). Post: check_quantization(cx) is empty (checked; a failure throws).
/// Throws QuantizeError when the solver fails, max_rounds is reached or the result does not validate;
/// cx.arc_length is then unchanged. Cost: rounds x (one ILP on n_arcs variables + check_separation).
QuantizeStats quantize(Complex& cx, const QuantizeOptions& opt);

}  // namespace hexc
